# Cessna 182 Skylane on JSBSim's bundled c182 model: the second GA type. (JSBSim also
# bundles a pa28, but that BETA model trims only below ~80 kt and goes NaN on the ground.)
name: c182
# --aircraft auto picks this file for X-Plane aircraft of these ICAO codes or .acf files.
match: ["C182", "Cessna_182*.acf"]
jsbsim_model: c182
description: Cessna 182 Skylane (JSBSim c182), normal category
vne_kt: 179          # POH section 2, airspeed limitations: V_NE 179 KIAS
vs_kt: 57            # measured on the JSBSim model: lowest trimmable level speed 57 KCAS
vs_inverted_kt: 71   # not published: V_s * sqrt(CL_max / |CL_min|) with |CL_min| ~ 0.65 CL_max
n_pos_g: 3.8         # normal category, flaps up (14 CFR 23.337)
n_neg_g: -1.52       # 0.4 * n_pos (14 CFR 23.337)
k_per_s: 0.08        # eq 12, same reasoning as the c172p
min_flying_ias_kt: 25
ground_agl_m: 2.0
initial:
  alt_msl_m: 1500
  ias_kt: 110
  heading_deg: 0
  lat_deg: 47.0
  lon_deg: -122.0
