# Identification of the dynamic parameters phi (SPEC §1) from logs (SPEC §10)
# with Ceres, and synthetic logs for it. The log and identified-robot file
# formats and the `identify --report` writer live in src/io/ but are compiled
# here (they belong to this capability); the report draws with formtune::io's
# gnuplot wrapper (src/io/plot.hpp).
add_library(formtune_identification
  identification.cpp
  excitation.cpp
  savitzky_golay.cpp
  ${PROJECT_SOURCE_DIR}/src/io/identification_log.cpp
  ${PROJECT_SOURCE_DIR}/src/io/identified_robot.cpp
  ${PROJECT_SOURCE_DIR}/src/io/identification_report.cpp
)
add_library(formtune::identification ALIAS formtune_identification)
target_include_directories(formtune_identification PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(formtune_identification PUBLIC formtune::models Ceres::ceres Eigen3::Eigen
  nlohmann_json::nlohmann_json PRIVATE formtune::io yaml-cpp)
