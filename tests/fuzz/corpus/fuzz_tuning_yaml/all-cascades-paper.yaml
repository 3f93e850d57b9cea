# All six cascades on both paper experiments, each at its best gains, ranked.
# Every cascade tunes the gains of this list that it uses (others are ignored):
#   pd: k1                      pd-di: k1, QD (u, w)          pd-smcv: k1, kV (u, w)
#   smc: lambda_pF, delta_c     smc-di: … and QD (u, w)       smc-smcv: … and kV (u, w)
#   build/formtune tune tuning/all-cascades-paper.yaml
scenarios:
  - {scenario: paper-exp1}
  - {scenario: paper-exp2}
controller: all
tune:
  k1: {lower: 0.1, upper: 20}
  lambda_pF: {lower: 0.1, upper: 10}
  delta_c: {lower: 0.05, upper: 5}
  QD: {lower: 0.5, upper: 50, per_component: true}
  kV: {lower: 0.05, upper: 10, per_component: true}
optimizer:
  threads: 2
