# A line abreast of 8 robots, 1.5 m apart, that changes into a column
# (robot 1 in front) between t = 20 s and 35 s, on a straight run along +x
# at 0.2 m/s. The shape moves along the C3 blend of docs/model.md §3.8.
#   build/formtune simulate examples/formations/line-abreast-8.yaml
# Written by make_formations.py.
robot:
  a: 0.2
  phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]
  saturation: {u_max: 0.75, w_max: 1.745}
reference:
  type: line
  start: [0, 0]
  direction: [1, 0]
  speed: 0.2
  theta: tangent
  shape: [[-5.25, 0], [-3.75, 0], [-2.25, 0], [-0.75, 0], [0.75, 0], [2.25, 0], [3.75, 0], [5.25, 0]]
  shape_changes:
    - {time: 20, duration: 15, shape: [[0, 5.25], [0, 3.75], [0, 2.25], [0, 0.75], [0, -0.75], [0, -2.25], [0, -3.75], [0, -5.25]]}
initial:
  - {x: 0.118208, y: 5.648, psi: 0}
  - {x: 0.363719, y: 3.45504, psi: 0}
  - {x: -0.211934, y: 2.24504, psi: 0}
  - {x: -0.309106, y: 1.05156, psi: 0}
  - {x: 0.291588, y: -1.14689, psi: 0}
  - {x: 0.233967, y: -2.02268, psi: 0}
  - {x: -0.351878, y: -3.65602, psi: 0}
  - {x: -0.143292, y: -5.60255, psi: 0}
simulation:
  duration: 60
controller:
  name: pd-smcv
