name: profile
description: >
  Paper Figs. 2-4: sigma_yy across the bin and down to y = 10, phi = 30, delta = 15, random
  internal and wall friction (zeta = 0.1). The workflow sets wall, phi, delta and effects per
  figure (params/config.yaml).
model: equilibrium
material: {phi: 30, delta: 15, state: passive}
effects:
  internal_friction: {zeta: 0.1}
  wall_friction: {zeta: 0.1}
grid: {dx: 0.02, depth: 10, cfl: 0.45, scheme: nt, limiter: minmod}
wall: paper
coupling: coefficient
ensemble: {realizations: 1, seed: 11}
output: {fields: [sigma_yy], x: all, y_every: 1}
