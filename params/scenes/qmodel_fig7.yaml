name: qmodel_fig7
description: >
  The q-model in the geometry of the paper's Figure 7: 50 sites across (the continuum's
  dx = 0.02), 2500 layers (50 bin widths deep), uniform q, periodic; the bottom layer.
model: qmodel
lattice: {width: 50, depth: 2500, neighbours: 2}
q: {distribution: uniform}
wall: periodic
ensemble: {realizations: 4000, seed: 12}
output: {fields: [w], y: [50]}
