name: fig2a
description: >
  Paper Figure 2a: sigma_yy at the centerline and the wall, no random friction,
  phi = 30, delta = 15, to y = 10.
model: equilibrium
material: {phi: 30, delta: 15, state: passive}
grid: {dx: 0.02, depth: 10, cfl: 0.5, scheme: nt, limiter: minmod}
wall: coulomb
coupling: coefficient
ensemble: {realizations: 1, seed: 1}
output: {fields: [sigma_xx, sigma_xy, sigma_yy], x: all, y_every: 1}
