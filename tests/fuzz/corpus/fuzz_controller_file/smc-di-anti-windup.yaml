cascade: smc-di
a: 0.2
phi_model: {from: robot.yaml}
saturation: {u_max: 0.5, w_max: 1.0}
anti_windup: conditional
gains:
  k1: 2
  lambda_pF: 1
  lambda_iF: 1
  delta_c: 0.6
  boundary_F: 0.5
  QD: [7, 7]
