# EN 1991-4 design loads of a wheat silo (Annex E, Table E.1: wheat, wall type D2).
# binstress loads params/scenes/wheat.yaml -o data/runs/wheat.loads.nc
name: wheat
model: janssen
silo: {shape: circular, diameter_m: 6, height_m: 24, action_class: 2}
bulk: {unit_weight_kN_m3: 9.0, K_m: 0.54, a_K: 1.11, mu_m: 0.38, a_mu: 1.16, phi_im: 30, a_phi: 1.12, C_op: 0.5, phi_r: 34}
grid: {dz_m: 0.1}
