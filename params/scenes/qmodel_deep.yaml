name: qmodel_deep
description: >
  The q-model of Coppersmith et al. (1996) with uniform q on the staggered lattice (N = 2),
  periodic, 256 sites wide and 2048 layers deep: P(v) of v = w / mean w at seven depths,
  against the mean-field law 4 v exp(-2 v) it approaches slowly.
model: qmodel
lattice: {width: 256, depth: 2048, neighbours: 2}
q: {distribution: uniform}
wall: periodic
ensemble: {realizations: 1000, seed: 11}
output: {fields: [w], y: [0.125, 0.25, 0.5, 1, 2, 4, 8]}   # layers 32 ... 2048
