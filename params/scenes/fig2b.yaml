name: fig2b
description: >
  Paper Figure 2b: as fig2a with random internal and wall friction (zeta = 0.1), read with the
  paper's literal wall condition psi = delta and the coefficient coupling.
model: equilibrium
material: {phi: 30, delta: 15, state: passive}
effects:
  internal_friction: {zeta: 0.1}
  wall_friction: {zeta: 0.1}
grid: {dx: 0.02, depth: 10, cfl: 0.45, scheme: nt, limiter: minmod}
wall: paper
coupling: coefficient
ensemble: {realizations: 16, chunk: 16, seed: 1}
output: {fields: [sigma_yy], x: [0.0, 0.5], y_every: 1}
