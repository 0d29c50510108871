name: fluct
description: >
  Paper Figs. 5-6: the centerline sigma_yy to y = 50 at every node level (uniform depth
  samples for spectra), 16 realizations. The workflow sets wall, phi, delta and effects.
  One fixed depth step for every variant (the stable one of the strictest, the Coulomb wall
  with random friction), because the per-level noise makes fluctuation amplitudes depend on
  dy: variants compared in one figure must share it.
model: equilibrium
material: {phi: 30, delta: 15, state: passive}
effects:
  internal_friction: {zeta: 0.1}
  wall_friction: {zeta: 0.1}
grid: {dx: 0.02, depth: 50, dy: 0.0007, scheme: nt, limiter: minmod}
wall: paper
coupling: coefficient
ensemble: {realizations: 16, chunk: 8, seed: 12}
output: {fields: [sigma_yy], x: [0.0], y_every: 1}
