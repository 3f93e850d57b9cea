# PD-SMCV tuned for an identified robot: each evaluation simulates paper-exp1
# on 8 plants drawn from phi ~ Normal(phi, 400 x covariance) of
# paper-identified-robot.yaml, i.e. 20 times the fit's standard errors (phi1
# about 4 % at one sigma instead of 0.2 %), the same 8 plants for every gain
# vector (seed 1), and minimizes the worst of them (docs/tuning.md, "Robust
# tuning").
#   build/formtune tune tuning/pd-smcv-identified.yaml
scenarios:
  - {scenario: paper-exp1}
controller: pd-smcv
tune:
  k1: {lower: 0.1, upper: 20}
  kV: {lower: 0.05, upper: 10}
robust:
  samples: 8
  from: paper-identified-robot.yaml
  inflate: 400
  aggregate: max
  seed: 1
optimizer:
  max_evaluations: 120
  threads: 2
