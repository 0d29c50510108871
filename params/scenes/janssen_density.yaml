name: janssen_density
description: >
  Stochastic Janssen equation with random packing density, eq. (randomdensity): additive
  Ito noise. Monte Carlo ensemble checked against the exact moments.
model: janssen-sde
material: {phi: 30, delta: 15, state: passive}
effects:
  density_noise: {eps: 0.3}
grid: {depth: 10, dy: 0.005, scheme: milstein}
ensemble: {realizations: 20000, chunk: 2500, seed: 2}
output: {fields: [sigma_bar], y_every: 4}
