# A wedge of 5 robots (robot 1 at the tip) whose centroid tracks a circle
# of radius 10 m at 0.02 rad/s (0.2 m/s), pointing along the path.
#   build/formtune simulate examples/formations/wedge-5.yaml --controller all
# Written by make_formations.py.
robot:
  a: 0.2
  phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]
  saturation: {u_max: 0.75, w_max: 1.745}
reference:
  type: circle
  center: [0, 0]
  radius: 10
  rate: 0.02
  theta: tangent
  shape: [[0, 2], [-1.5, 0.5], [1.5, 0.5], [-3, -1], [3, -1]]
initial:
  - {x: 10.1182, y: 2.198, psi: 1.5708}
  - {x: 8.86372, y: 0.00504251, psi: 1.5708}
  - {x: 11.2881, y: 0.295045, psi: 1.5708}
  - {x: 6.69089, y: -0.898439, psi: 1.5708}
  - {x: 13.2916, y: -1.59689, psi: 1.5708}
simulation:
  duration: 60
controller:
  name: pd-smcv
