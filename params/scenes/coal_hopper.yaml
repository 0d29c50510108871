# A conical coal hopper designed by Jenike's method (binstress hopper; docs/hopper.md)
name: coal_hopper
hopper: {shape: conical, half_angle_deg: 27.5, outlet_m: 0.3}
bulk:
  effective_friction_deg: 30
  wall_friction_deg: 19
  density_kg_m3: 1300
  flow_function: {sigma1_kPa: [1, 2, 4, 8], sigma_c_kPa: [0.6, 0.7, 0.9, 1.3]}
random: {wall_friction_deg: {std: 2}, realizations: 100000, seed: 1}
