# The wheat silo of wheat.yaml with random wall friction: mu(z) = mu_m (1 + cov g(z)), g the
# unit Ornstein-Uhlenbeck process of correlation length 0.5 m (docs/loads.md).
name: wheat_stochastic
model: janssen-sde
silo: {shape: circular, diameter_m: 6, height_m: 24, action_class: 2}
bulk: {unit_weight_kN_m3: 9.0, K_m: 0.54, a_K: 1.11, mu_m: 0.38, a_mu: 1.16, phi_im: 30, a_phi: 1.12, C_op: 0.5, phi_r: 34}
grid: {dz_m: 0.05}
effects: {wall_friction_noise: {cov: 0.2, correlation_length_m: 0.5}}
ensemble: {realizations: 4000, chunk: 1000, seed: 7}
