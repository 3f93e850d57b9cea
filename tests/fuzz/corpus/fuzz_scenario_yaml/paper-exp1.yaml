# paper-exp1 — Experiment 1 of Camino et al. 2024 (Section 4.1): path following
# without disturbance, 50 s, continuous mode, the paper's gains of Section 4.
#
# From the paper: phi (Section 3.3), the reference circle x = 1 + 10 cos(0.01 t),
# y = 1 + 10 sin(0.01 t), the duration (50 s) and every gain.
# Our choices (the paper gives none of them, docs/model.md §7): the point-of-interest
# distance a = 0.2 m; the triangle d1 = d2 = 2 m, beta = pi/3; theta tangent to
# the path; the initial poses (robots at rest, heading pi/2); the sixth k1 entry
# (the paper prints "[11251]" for a 6x6 diagonal); switch_width = 0.05.
robot:
  a: 0.2
  phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]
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
  name: pd-smcv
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
