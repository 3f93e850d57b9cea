# The paper's robots through an S-bend from a path planner
# (examples/paths/planner.csv: points without times), run at 0.15 m/s.
#   build/formtune simulate examples/paths/planner.yaml --controller all
robot:
  a: 0.2
  phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]
reference:
  type: waypoints
  file: planner.csv                    # x, y; relative to this file
  speed: 0.15                          # [m/s]: the times come from the arc length
  d1: 2.0
  d2: 2.0
  beta: 1.0471975511965976
initial:
  - {x: 10.5, y: 1.5, psi: 1.5707963267948966}
  - {x: 9.5, y: 0.0, psi: 1.5707963267948966}
  - {x: 11.5, y: -0.5, psi: 1.5707963267948966}
simulation:
  duration: 130
controller:
  name: pd-smcv
