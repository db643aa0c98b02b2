# The V-n diagram: n_max(V) = min(n_pos, (V / V_s)^2). A full-power dive builds speed,
# then a wings-level pull with the load factor rising at 1.5 g/s crosses the positive
# load-factor limit (the structural n_pos, or the stall curve if the speed has bled off),
# and the pilot unloads back to level flight.
name: high-g
description: dive, then a pull with the load factor rising at 1.5 g/s to the V-n limit; unload at 13.5 s
duration_s: 40
start:
  alt_agl_m: 2000
phases:
  - at_s: 0
    label: level
    gamma_deg: 0
  - at_s: 2
    label: full-power dive for speed
    gamma_deg: -15
    throttle: 1.0
  - at_s: 10
    label: pull
    nz_g: 9.5
    nz_rate_gps: 1.5
  - at_s: 13.5
    label: unload, level, trim speed
    gamma_deg: 0
    ias_ratio: 1.0
expect:
  - limit: nz_upper
    near_s: 12
    tolerance_s: 2
