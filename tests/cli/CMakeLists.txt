formtune_add_test(cli_test SOURCES cli_test.cpp hardening_cli_test.cpp simulate_report_cli_test.cpp LIBS formtune::reports formtune::presets)
