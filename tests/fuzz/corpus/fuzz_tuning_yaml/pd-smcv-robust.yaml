# PD-SMCV tuned for a plant known to ±20 %: each evaluation simulates
# paper-exp1 on 8 plants whose phi_i are the nominal ones times independent
# factors uniform in [0.8, 1.2], the same 8 plants for every gain vector
# (common random numbers, seed 1), and minimizes the worst of them.
#   build/formtune tune tuning/pd-smcv-robust.yaml
scenarios:
  - {scenario: paper-exp1}
controller: pd-smcv
tune:
  k1: {lower: 0.1, upper: 20}
  kV: {lower: 0.05, upper: 10}
robust:
  samples: 8
  phi_spread: 0.2
  aggregate: max
  seed: 1
optimizer:
  max_evaluations: 250
  threads: 2
