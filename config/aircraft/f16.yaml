name: f16
jsbsim_model: f16
description: General Dynamics F-16, JSBSim's bundled f16 model (fly-by-wire g-command stick).
vne_kt: 800
vs_kt: 130
vs_inverted_kt: 180
n_pos_g: 9.0
n_neg_g: -3.0
k_per_s: 0.1
min_flying_ias_kt: 60
ground_agl_m: 2.5
pilot:
  nz_cmd_max_g: 6.0  # the pilot may pull hard in a fighter (floor recovery, turns)
initial:
  alt_msl_m: 4500
  ias_kt: 350
  heading_deg: 0
  lat_deg: 47.0
  lon_deg: -122.0
