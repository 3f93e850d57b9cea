# The paper's robustness study generalized (docs/cluster.md): the six
# cascades with the paper's gains on experiment 2, the disturbance factor k
# (every plant phi_i becomes k phi_i at t = 50 s) from 1 to 20.
#   formtune sweep tuning/sweep-disturbance.yaml --figure reports/sweep-disturbance
scenario: paper-exp2
controllers: [pd, smc, pd-di, pd-smcv, smc-smcv, smc-di]
perturbation:
  disturbance_factor: {from: 1, to: 20, points: 20}
