# The paper's robots and pd-smcv on a survey leg (examples/paths/survey.csv):
# north 8 m, a half turn of radius 2 m, south 8 m, at 0.2 m/s.
#   build/formtune simulate examples/paths/survey.yaml --controller all
robot:
  a: 0.2
  phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]
  saturation: {u_max: 0.75, w_max: 1.745}
reference:
  type: waypoints
  file: survey.csv                     # t, x, y; relative to this file
  d1: 2.0
  d2: 2.0
  beta: 1.0471975511965976
  theta: tangent                       # robot 1 leads along the path
initial:
  - {x: 10.5, y: 1.5, psi: 1.5707963267948966}
  - {x: 9.5, y: 0.0, psi: 1.5707963267948966}
  - {x: 11.5, y: -0.5, psi: 1.5707963267948966}
simulation:
  duration: 110
controller:
  name: pd-smcv
