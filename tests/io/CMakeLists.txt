formtune_add_test(io_test
  SOURCES scenario_yaml_test.cpp reproduce_report_test.cpp hardening_test.cpp plot_test.cpp simulate_report_test.cpp
  LIBS formtune::simulation)
