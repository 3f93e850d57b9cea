# formtune_tuning: automated gain tuning with NLopt (issue 3) and the tuning
# file loader (src/io/tuning_yaml.cpp, compiled here so that formtune_io does
# not depend on the tuner).
# The top level's find_package(NLopt) loads either NLopt config (C or C++);
# the tuner uses the C API, which both libraries export.
if(TARGET NLopt::nlopt)
  set(FORMTUNE_NLOPT_TARGET NLopt::nlopt)
else()
  set(FORMTUNE_NLOPT_TARGET NLopt::nlopt_cxx)
endif()
add_library(formtune_tuning
  tuning_problem.cpp
  gain_space.cpp
  cost.cpp
  tuner.cpp
  resume.cpp
  sweep.cpp
  ${PROJECT_SOURCE_DIR}/src/io/tuning_yaml.cpp
  ${PROJECT_SOURCE_DIR}/src/io/tuning_output.cpp
  ${PROJECT_SOURCE_DIR}/src/io/sweep_yaml.cpp
  ${PROJECT_SOURCE_DIR}/src/io/sweep_output.cpp
  ${PROJECT_SOURCE_DIR}/src/io/tuning_report.cpp
)
add_library(formtune::tuning ALIAS formtune_tuning)
target_include_directories(formtune_tuning PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(formtune_tuning PUBLIC formtune::io ${FORMTUNE_NLOPT_TARGET} Threads::Threads)
