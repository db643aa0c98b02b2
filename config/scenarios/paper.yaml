name: paper
description: level, pull-up at 33 s, climb nears the gamma upper limit, left turn to the bank limit
duration_s: 95
phases:
  - at_s: 0
    label: level
    gamma_deg: 0
  - at_s: 33
    label: pull-up
    gamma_deg: 15
    throttle: 1.0
  - at_s: 58
    label: level off, roll left
    gamma_deg: 0
    bank_deg: -65
    ias_ratio: 1.0
expect:
  - limit: gamma_upper
    near_s: 47
  - limit: bank
    near_s: 70
