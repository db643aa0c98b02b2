name: c172p
jsbsim_model: c172p
description: Cessna 172P Skyhawk, JSBSim's bundled c172p model (the default aircraft).
vne_kt: 158
vs_kt: 48
vs_inverted_kt: 60
n_pos_g: 3.8
n_neg_g: -1.52
k_per_s: 0.07
min_flying_ias_kt: 25
ground_agl_m: 2.0
initial:
  alt_msl_m: 1500
  ias_kt: 100
  heading_deg: 0
  lat_deg: 47.0
  lon_deg: -122.0
