# Controllers ← simulation ← file formats. Libraries never print or exit.
add_library(formtune_controllers
  controllers/cascade.cpp
)
add_library(formtune::controllers ALIAS formtune_controllers)
target_include_directories(formtune_controllers PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(formtune_controllers PUBLIC formtune::models)

add_library(formtune_simulation
  simulation/scenario.cpp
  simulation/simulator.cpp
  simulation/reproduce.cpp
)
add_library(formtune::simulation ALIAS formtune_simulation)
target_link_libraries(formtune_simulation PUBLIC formtune::controllers
  SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
  SUNDIALS::sunlinsoldense_shared Threads::Threads)

add_library(formtune_io
  io/yaml_reader.cpp
  io/scenario_yaml.cpp
  io/result_output.cpp
  io/plot.cpp
  io/reproduce_report.cpp
)
add_library(formtune::io ALIAS formtune_io)
target_link_libraries(formtune_io PUBLIC formtune::simulation formtune::presets yaml-cpp nlohmann_json::nlohmann_json)
