name: shortbin_density
description: >
  The short bin of Mueth, Jaeger and Nagel (1998) as the continuum sees it: aspect ratio
  1.25, internal and wall friction 15 and 10 degrees (low-friction glass beads and
  acrylic), paper wall, random density; sigma_yy across the bottom.
model: equilibrium
material: {phi: 15, delta: 10, state: passive}
effects: {density: {zeta: 0.25}}
grid: {dx: 0.02, depth: 1.25}
wall: paper
ensemble: {realizations: 2000, seed: 21}
output: {fields: [sigma_yy], x: all, y: [1.25]}
