# SMC-SMCV with lambda_pF and delta_c per component (12 tuned values) on
# paper-exp1: the 12-value problem of docs/tuning.md, "Gradient chains".
scenarios:
  - {scenario: paper-exp1}
controller: smc-smcv
tune:
  lambda_pF: {lower: 0.1, upper: 10, per_component: true}
  delta_c: {lower: 0.05, upper: 5, per_component: true}
optimizer:
  threads: 2
