# PD-SMCV on both paper experiments (the first example of docs/tuning.md): the outer PD gain k1,
# one value for the six components, and the inner SMCV switching gain kV, one
# per velocity channel (u, w), searched on a log scale with the default
# optimizer (GN_DIRECT_L then LN_BOBYQA, 150 + 75 n evaluations).
#   build/formtune tune tuning/pd-smcv-paper.yaml
scenarios:
  - {scenario: paper-exp1}
  - {scenario: paper-exp2}
controller: pd-smcv
tune:
  k1: {lower: 0.1, upper: 20, scale: log}
  kV: {lower: 0.05, upper: 10, scale: log, per_component: true}
optimizer:
  threads: 2
