# The manoeuvre of the paper's Figs 14-21 (section 4.2): level flight, a pull-up at 33 s
# into a steep climb whose flight-path angle meets the upper gamma limit (eq 14, from the
# stall speed) around 47 s, the pilot easing the climb off, then a left turn that reaches
# the overall bank limit (60 deg) around 70 s, and the roll-out.
name: paper
description: level, pull-up at 33 s to the gamma upper limit (~47 s), left turn to the bank limit (~70 s)
duration_s: 95
phases:
  - at_s: 0
    label: level, trim speed
    gamma_deg: 0
  - at_s: 33
    label: pull-up into a steep full-power climb
    gamma_deg: 15
    throttle: 1.0
  - at_s: 50
    label: the pilot feels the limit and eases the climb off
    gamma_deg: 0
    ias_ratio: 1.0
  - at_s: 62
    label: steep left turn
    bank_deg: -62
    bank_rate_dps: 7.5
  - at_s: 76
    label: roll out, level
    bank_deg: 0
    bank_rate_dps: 10
expect:
  - limit: gamma_upper
    near_s: 47
    tolerance_s: 4
  - limit: bank
    near_s: 70
    tolerance_s: 3
