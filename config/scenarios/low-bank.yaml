# Eq 15: the bank limit falls with height above terrain (0 deg at 2 m, 20 deg at 15 m).
# A banked descent towards the ground: holding 15 deg of bank while descending from 60 m
# to 8 m above flat terrain crosses the height-dependent bank limit at about 11.8 m
# (20 * (h - 2) / 13 = 15), whatever the aircraft; then the pilot rolls level and climbs.
name: low-bank
description: banked descent to 8 m above terrain; crosses the eq 15 bank limit near 11.8 m
duration_s: 60
start:
  alt_agl_m: 60
phases:
  - at_s: 0
    label: level at 60 m
    height_agl_m: 60
  - at_s: 5
    label: gentle right bank
    bank_deg: 15
    bank_rate_dps: 5
  - at_s: 10
    label: banked descent towards 8 m
    height_agl_m: 8
    height_gamma_max_deg: 2
  - at_s: 45
    label: wings level, climb away
    bank_deg: 0
    height_agl_m: 60
expect:
  - limit: bank_height
    near_s: 39
    tolerance_s: 5
