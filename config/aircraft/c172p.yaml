# Cessna 172P Skyhawk on JSBSim's bundled c172p model: the default aircraft.
# Every key is explained in config/example.yaml; sources in docs/aircraft.md.
name: c172p
# --aircraft auto picks this file for X-Plane aircraft of these ICAO codes or .acf files.
match: ["C172", "Cessna_172*.acf"]
jsbsim_model: c172p
description: Cessna 172P Skyhawk (JSBSim c172p), normal category
vne_kt: 158          # POH section 2, airspeed limitations: V_NE 158 KIAS
vs_kt: 48            # measured on the JSBSim model: lowest trimmable level speed 47 KCAS
vs_inverted_kt: 60   # not published: V_s * sqrt(CL_max / |CL_min|) with |CL_min| ~ 0.65 CL_max
n_pos_g: 3.8         # normal category, flaps up (14 CFR 23.337: 3.8 g at most)
n_neg_g: -1.52       # 0.4 * n_pos (14 CFR 23.337)
k_per_s: 0.07        # eq 12: trimmed at 100 kt the stall-side gamma limit sits ~11 deg up
min_flying_ias_kt: 25
ground_agl_m: 2.0    # the model's CG rests 1.33 m above the ground on its gear
initial:
  alt_msl_m: 1500
  ias_kt: 100
  heading_deg: 0
  lat_deg: 47.0
  lon_deg: -122.0
