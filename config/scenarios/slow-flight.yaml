# Eq 14 (from V_stall): the upper bound on gamma. Level flight at idle power: the speed
# decays, and the steepest climb that keeps dV/dt >= k (V_stall - V) falls below level
# flight before the stall; the pilot then adds full power.
name: slow-flight
description: level deceleration at idle crosses the upper gamma limit (eq 14, V_stall); power at 40 s
duration_s: 60
phases:
  - at_s: 0
    label: level
    gamma_deg: 0
  - at_s: 5
    label: idle, hold level
    throttle: 0.0
  - at_s: 40
    label: full power, hold level
    throttle: 1.0
  - at_s: 50
    label: back to trim speed
    ias_ratio: 1.0
expect:
  - limit: gamma_upper
    near_s: 20
    tolerance_s: 5
