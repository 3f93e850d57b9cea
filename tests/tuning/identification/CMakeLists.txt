# Identification: the library (its formats, reports and commands are tested
# under tests/formats, tests/reports and tests/cli).
formtune_add_test(identification_test
  SOURCES identification_test.cpp
  LIBS formtune::identification_formats)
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
