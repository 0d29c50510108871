name: fig7_field
description: >
  Figure 7 with correlated friction: as fig7.yaml, both frictions random fields of
  correlation length 0.1 D (docs/fields.md), 2,000 realizations; the centreline at y = 50.
model: equilibrium
material: {phi: 30, delta: 15, state: passive}
effects:
  internal_friction: {zeta: 0.1, correlation_length: 0.1}
  wall_friction: {zeta: 0.1, correlation_length: 0.1}
grid: {dx: 0.02, depth: 50, cfl: 0.45, scheme: nt, limiter: minmod}
wall: paper
coupling: coefficient
ensemble: {realizations: 2000, seed: 7}
output: {fields: [sigma_yy], x: [0.0], y: [50.0]}
