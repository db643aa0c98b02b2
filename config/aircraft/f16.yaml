# General Dynamics F-16 on JSBSim's bundled f16 model (fly-by-wire: the stick commands
# load factor and roll rate): the fast aircraft.
name: f16
# --aircraft auto picks this file for X-Plane aircraft of these ICAO codes or .acf files.
match: ["F16", "F-16*.acf", "F16*.acf"]
jsbsim_model: f16
description: F-16 (JSBSim f16), fly-by-wire fighter
vne_kt: 800          # F-16 airspeed limit 800 KCAS (and Mach 2.05, not modelled here)
vs_kt: 122           # measured on the JSBSim model: lowest trimmable level speed 121 KCAS
vs_inverted_kt: 180  # not published; the flight control system limits negative alpha hard
n_pos_g: 9.0         # F-16 symmetric limit load factor +9 g
n_neg_g: -3.0        # and -3 g
k_per_s: 0.1         # eq 12
min_flying_ias_kt: 60
ground_agl_m: 2.5    # the model's CG rests 1.66 m above the ground on its gear
pilot:
  nz_cmd_max_g: 6.0  # the pilot may pull hard in a fighter (floor recovery, turns)
initial:
  alt_msl_m: 4500
  ias_kt: 350
  heading_deg: 0
  lat_deg: 47.0
  lon_deg: -122.0
