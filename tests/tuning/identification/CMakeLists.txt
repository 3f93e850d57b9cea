# Identification: library tests and the identify/excite command line.
formtune_add_test(identification_test
  SOURCES identification_test.cpp
  LIBS formtune::identification_formats)
formtune_add_test(identification_io_test
  SOURCES identification_io_test.cpp
  LIBS formtune::identification_formats)
formtune_add_test(identification_cli_test
  SOURCES identification_cli_test.cpp
  LIBS formtune::identification_formats)
formtune_add_test(identification_report_test
  SOURCES identification_report_test.cpp
  LIBS formtune::reports)
formtune_add_test(identification_delay_test
  SOURCES identification_delay_test.cpp
  LIBS formtune::identification_formats)
formtune_add_test(identification_adequacy_test
  SOURCES identification_adequacy_test.cpp
  LIBS formtune::identification_formats)
formtune_add_test(identification_poses_test
  SOURCES identification_poses_test.cpp
  LIBS formtune::identification_formats)
formtune_add_test(segment_cost_test
  SOURCES segment_cost_test.cpp
  LIBS formtune::identification_formats)
