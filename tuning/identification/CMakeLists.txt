# Identification of the dynamic parameters phi (docs/model.md §1) from logs
# with Ceres, synthetic logs for it, the log and identified-robot file formats
# and the `identify --report` writer (figures through formtune::plot).
add_library(formtune_identification
  options.cpp
  robust_statistics.cpp
  identifier.cpp
  equation_error.cpp
  output_error.cpp
  segment_cost.cpp
  identifiability.cpp
  fit_quality.cpp
  adequacy.cpp
  honest_covariance.cpp
  pose_log.cpp
  identify.cpp
  excitation.cpp
  savitzky_golay.cpp
  identification_log.cpp
  identified_robot.cpp
  identification_report.cpp
)
add_library(formtune::identification ALIAS formtune_identification)
# formtune::simulation: the identified-robot file's struct and its one reader
# (scenarios read the file too); the rest of identification uses the models.
target_link_libraries(formtune_identification PUBLIC formtune::models formtune::simulation Ceres::ceres
  nlohmann_json::nlohmann_json PRIVATE formtune::io formtune::plot)
