name: fluct
model: equilibrium
material: {phi: 30, delta: 15}
grid: {dx: 0.1, depth: 22}
ensemble: {realizations: 2, seed: 1}
output: {fields: [sigma_yy], x: [0.0]}
