name: sde_density
model: janssen-sde
material: {phi: 30, delta: 15}
effects: {density_noise: {eps: 0.3}}
grid: {depth: 4, dy: 0.01}
ensemble: {realizations: 200, chunk: 100, seed: 2}
