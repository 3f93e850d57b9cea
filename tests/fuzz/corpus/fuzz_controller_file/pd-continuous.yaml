# formtune controller file (docs/formats.md §6): pd, tuned by formtune tune t.yaml (a continuous cascade without saturation)
# cost 0.46362358852031105 over 1 scenario(s); a, phi_model, saturation and sample_time of s.yaml
cascade: pd
a: 0.2
phi_model: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]
anti_windup: none
gains:
  k1: [1.4677992676220695, 1.4677992676220695, 1.4677992676220695, 1.4677992676220695, 1.4677992676220695, 1.4677992676220695]
  lambda_pF: [1, 1, 1, 1, 1, 1]
  lambda_iF: [1, 1, 1, 1, 1, 1]
  delta_c: [0.6, 0.6, 0.6, 0.6, 0.6, 0.6]
  boundary_F: [0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
  QD: [7, 7]
  lambda_pV: [1, 1]
  lambda_iV: [1, 1]
  kV: [1.5, 1.5]
  switch_width: [0.05, 0.05]
  switch: sigmoid
