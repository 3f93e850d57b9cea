# The robust tuning cost of the MPI throughput measurement (docs/cluster.md):
# 2 scenarios × 16 plant samples = 32 simulations per evaluation.
scenarios: [paper-exp1, paper-exp2]
controller: pd-smcv
tune: {k1: {lower: 0.1, upper: 20}, kV: {lower: 0.05, upper: 10, per_component: true}}
robust: {samples: 16, phi_spread: 0.2, seed: 1}
optimizer: {max_evaluations: 30, threads: 1}
