# Monte Carlo over the plant (docs/cluster.md): 64 plants with each
# phi_i times a uniform factor in [0.7, 1.3] (the same draws as `tune`'s
# robust samples with this seed), the compensated cascades on experiment 1.
scenario: paper-exp1
controllers: [pd-di, pd-smcv, smc-smcv, smc-di]
perturbation:
  phi_spread: {spread: 0.3, samples: 64, seed: 1}
