# The file-format layer of docs/architecture.md: every reader and writer
# (scenarios, controller and robot files, tuning and sweep files, histories,
# logs, traces, JSON results) above the numeric layers, which know no format.
# Three libraries, so that a project that reads scenarios does not look for
# NLopt or Ceres (the installed package's components, docs/embedding.md).

# The strict YAML reader, atomic output files, locks and bounded input
# reading; scenarios, controller and identified-robot files, simulation
# results as JSON and traces as CSV.
add_library(formtune_formats
  yaml_reader.cpp
  csv_table.cpp
  waypoint_file.cpp
  atomic_file.cpp
  scenario_yaml.cpp
  controller_file.cpp
  identified_robot_file.cpp
  result_output.cpp
)
add_library(formtune::formats ALIAS formtune_formats)
target_link_libraries(formtune_formats
  PUBLIC formtune::simulation yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE formtune::presets)

# Tuning and sweep files, their histories and results.
if(TARGET formtune_tuning)
  add_library(formtune_tuning_formats
    history.cpp
    tuning_history.cpp
    sweep_history.cpp
    tuning_yaml.cpp
    sweep_yaml.cpp
    tuning_json.cpp
    sweep_output.cpp
  )
  add_library(formtune::tuning_formats ALIAS formtune_tuning_formats)
  target_link_libraries(formtune_tuning_formats PUBLIC formtune::formats formtune::tuning)
endif()

# Identification logs (velocities, commands, poses), identified-robot files
# and identification results.
if(TARGET formtune_identification)
  add_library(formtune_identification_formats
    identification_log.cpp
    pose_log_file.cpp
    identified_robot.cpp
    identification_json.cpp
  )
  add_library(formtune::identification_formats ALIAS formtune_identification_formats)
  target_link_libraries(formtune_identification_formats
    PUBLIC formtune::formats formtune::identification)
endif()
