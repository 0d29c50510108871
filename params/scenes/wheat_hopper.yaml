# EN 1991-4 loads of a slender wheat silo with a conical hopper (the first example of
# docs/loads.md, by hand there): d 6 m, h_c 24 m, a concrete wall 0.25 m thick.
# binstress loads params/scenes/wheat_hopper.yaml --report wheat_hopper.html
name: wheat_hopper
model: janssen
silo:
  shape: circular
  diameter_m: 6
  height_m: 24
  action_class: 2
  wall_thickness_m: 0.25
  hopper: {height_m: 4.5, outlet_diameter_m: 0.6}
bulk: {unit_weight_kN_m3: 9.0, K_m: 0.54, a_K: 1.11, mu_m: 0.38, a_mu: 1.16, phi_im: 30, a_phi: 1.12, C_op: 0.5, phi_r: 34}
grid: {dz_m: 0.1}
