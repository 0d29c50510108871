name: fig7
model: equilibrium
material: {phi: 30, delta: 15}
effects: {internal_friction: {zeta: 0.1}, wall_friction: {zeta: 0.1}}
grid: {dx: 0.1, depth: 50}
wall: paper
ensemble: {realizations: 60, chunk: 30, seed: 3}
output: {fields: [sigma_yy], x: [0.0], y: [50.0]}
