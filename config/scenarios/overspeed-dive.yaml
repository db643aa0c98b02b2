# Eq 13 (from V_NE): the lower bound on gamma. A full-power dive: as the speed builds,
# the steepest descent that still keeps dV/dt <= k (V_NE - V) rises towards level flight,
# so the dive crosses the lower gamma limit; the pilot then pulls out with idle power.
name: overspeed-dive
description: full-power 25 deg dive crosses the lower gamma limit (eq 13, V_NE); pull-out at 40 s
duration_s: 60
start:
  alt_agl_m: 2000
floor_agl_m: 900  # a fast jet pulls out here instead of flying into the ground
phases:
  - at_s: 0
    label: level
    gamma_deg: 0
  - at_s: 5
    label: full-power dive
    gamma_deg: -25
    throttle: 1.0
  - at_s: 40
    label: pull out, idle
    gamma_deg: 0
    throttle: 0.0
  - at_s: 50
    label: back to trim speed
    ias_ratio: 1.0
expect:
  - limit: gamma_lower
    near_s: 9
    tolerance_s: 3
