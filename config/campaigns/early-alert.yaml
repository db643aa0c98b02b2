# The second campaign of docs/campaigns.md: the worked example's warning came about half a
# second before the exceedance, at or below a human reaction time. Does a display that
# alerts earlier (alert_above_prox 0.45 instead of the layout's 0.6) keep the same pilot
# inside more often, and at what cost in alerts? The same flights as the worked example
# (its "default" rows are reused by key when run into the same --out), vest pilot only.
name: early-alert
description: the vest pilot of the worked example, the default display against one that alerts earlier
aircraft: [c172p, c182]
scenarios:
  - {name: paper, lead_in_s: 2, until_s: 22}
  - {name: high-g, until_s: 16}
  - {name: low-bank, lead_in_s: 1, until_s: 40}
  - {name: overspeed-dive, lead_in_s: 2, until_s: 14}
  - {name: slow-flight, lead_in_s: 2, until_s: 22}
pilots: [reacting]
seeds: {first: 0, last: 24}
displays:
  - {name: default, layout: default, flc: paper}
  - {name: early, layout: default, alert_above_prox: 0.45, flc: paper}
