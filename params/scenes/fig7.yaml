name: fig7
description: >
  Paper Figure 7: centerline sigma_yy at y = 50 over 10,000 realizations, phi = 30,
  delta = 15, random internal and wall friction (zeta = 0.1), paper wall reading
  (psi = delta), coefficient coupling. Only the one number per realization is kept.
model: equilibrium
material: {phi: 30, delta: 15, state: passive}
effects:
  internal_friction: {zeta: 0.1}
  wall_friction: {zeta: 0.1}
grid: {dx: 0.02, depth: 50, cfl: 0.45, scheme: nt, limiter: minmod}
wall: paper
coupling: coefficient
ensemble: {realizations: 10000, chunk: 500, seed: 7}
output: {fields: [sigma_yy], x: [0.0], y: [50.0]}
