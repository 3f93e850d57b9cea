# PD with k1 per component (6 tuned values) on both paper experiments: the
# 6-value problem of docs/tuning.md, "Gradient chains".
scenarios:
  - {scenario: paper-exp1}
  - {scenario: paper-exp2}
controller: pd
tune:
  k1: {lower: 0.1, upper: 20, per_component: true}
optimizer:
  threads: 2
