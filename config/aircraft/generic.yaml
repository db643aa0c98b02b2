# The fallback of --aircraft auto: X-Plane flies an aircraft no file's match: list names.
# X-Plane's own V_NE, V_s and load limits replace these where it reports them
# (docs/xplane.md, "Which aircraft"); every other value is this file's. Conservative:
# a light aircraft's low V_NE and g limits, a high stall speed, so the display warns
# early rather than late for an aircraft it does not know.
name: generic
jsbsim_model: c172p  # only for --source jsbsim --aircraft generic
description: Unknown aircraft, conservative light-aircraft limits
vne_kt: 140          # below every GA type in config/aircraft/ (c172p 158, c182 179)
vs_kt: 60            # above the c172p's and c182's clean stall (48, 57)
vs_inverted_kt: 75   # V_s * sqrt(1 / 0.65), as for the other files
n_pos_g: 3.0         # below normal category's 3.8 g
n_neg_g: -1.2        # 0.4 * n_pos
k_per_s: 0.07
min_flying_ias_kt: 25
ground_agl_m: 2.0
initial:
  alt_msl_m: 1500
  ias_kt: 100
  heading_deg: 0
  lat_deg: 47.0
  lon_deg: -122.0
