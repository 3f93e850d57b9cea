# pd-smcv tuned on a user's path: the survey leg of examples/paths/survey.yaml
# (waypoints from examples/paths/survey.csv, 110 s, the commands saturated at
# the robots' limits), with the effort weighed in.
#   build/formtune tune tuning/pd-smcv-survey.yaml --out pd-smcv-survey.controller.yaml
scenarios:
  - {scenario: ../examples/paths/survey.yaml}
controller: pd-smcv
tune:
  k1: {lower: 0.1, upper: 20, scale: log}
  kV: {lower: 0.001, upper: 10, scale: log, per_component: true}
objective:
  effort: 0.01
optimizer:
  threads: 2
