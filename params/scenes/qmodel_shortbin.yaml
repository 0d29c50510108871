name: qmodel_shortbin
description: >
  The short bin of Mueth et al. (1998) as the q-model sees it: 48 sites across, 60 layers
  (aspect ratio 1.25), uniform q, walls that carry a fraction 0.18 (tan 10 degrees, a choice:
  the q-model has no friction angle) of what would leave the bin; the bottom layer.
model: qmodel
lattice: {width: 48, depth: 60, neighbours: 2}
q: {distribution: uniform}
wall: {transfer: 0.18}
ensemble: {realizations: 2000, seed: 22}
output: {fields: [w], y: [1.25]}
