name: profile
model: equilibrium
material: {phi: 30, delta: 15}
grid: {dx: 0.1, depth: 3}
ensemble: {realizations: 1, seed: 1}
output: {fields: [sigma_yy], x: all}
