# Identification of the dynamic parameters phi (docs/model.md §1) from logs
# with Ceres, synthetic logs for it and logs from poses: numeric only (the log
# and identified-robot files are src/formats', the report src/reports').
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
)
add_library(formtune::identification ALIAS formtune_identification)
target_link_libraries(formtune_identification PUBLIC formtune::models Ceres::ceres)
