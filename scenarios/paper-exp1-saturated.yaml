# paper-exp1 with the commands saturated at |u_ref| <= 0.5 m/s and
# |w_ref| <= 1 rad/s (docs/model.md §1.4), smc-smcv: the start asks for up to
# 4.8 m/s and 6.5 rad/s, so every command is clamped for the first seconds and
# the integrals z_F, z_V wind up (docs/model.md §5.6).
#   build/formtune simulate scenarios/paper-exp1-saturated.yaml --controller all --report /tmp/sat
robot:
  a: 0.2
  phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]
  saturation: {u_max: 0.5, w_max: 1.0}
reference:
  type: circle
  center: [1, 1]
  radius: 10
  rate: 0.01
  d1: 2.0
  d2: 2.0
  beta: 1.0471975511965976
  theta: tangent
initial:
  - {x: 10.5, y: 1.5, psi: 1.5707963267948966}
  - {x: 9.5, y: 0.0, psi: 1.5707963267948966}
  - {x: 11.5, y: -0.5, psi: 1.5707963267948966}
simulation:
  duration: 50
controller:
  name: smc-smcv
  gains:
    k1: [1, 1, 2, 5, 1, 1]
    lambda_pF: 1
    lambda_iF: 1
    delta_c: 0.6
    boundary_F: 0.5
    QD: 7
    lambda_pV: 1
    lambda_iV: 1
    kV: 1.5
    switch: sigmoid
    switch_width: 0.05
