# EN 1991-4 loads of a low wheat silo on a flat bottom (the second example of docs/loads.md):
# d 6 m, h_c 9 m, h_c/d_c = 1.5 (intermediate: 5.3, with the filling pile of phi_r = 34 deg).
name: wheat_squat
model: janssen
silo: {shape: circular, diameter_m: 6, height_m: 9, action_class: 2, wall_thickness_m: 0.25, bottom: flat}
bulk: {unit_weight_kN_m3: 9.0, K_m: 0.54, a_K: 1.11, mu_m: 0.38, a_mu: 1.16, phi_im: 30, a_phi: 1.12, C_op: 0.5, phi_r: 34}
grid: {dz_m: 0.1}
