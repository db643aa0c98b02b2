name: c182
jsbsim_model: c182
description: Cessna 182 Skylane, JSBSim's bundled c182 model.
vne_kt: 179
vs_kt: 54
vs_inverted_kt: 68
n_pos_g: 3.8
n_neg_g: -1.52
k_per_s: 0.08
min_flying_ias_kt: 25
ground_agl_m: 2.0
initial:
  alt_msl_m: 1500
  ias_kt: 110
  heading_deg: 0
  lat_deg: 47.0
  lon_deg: -122.0
