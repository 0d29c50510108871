name: janssen_moments
description: Closed forms only - Janssen mean and the exact std of the friction-noise SDE.
model: janssen
material: {phi: 30, delta: 15}
effects:
  friction_noise: {eps: 0.3}
grid: {depth: 10, dy: 0.01}
