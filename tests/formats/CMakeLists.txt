# The file formats (src/formats): the scenario reader and what every reader
# must refuse (sizes, encodings, aliases, non-regular files).
formtune_add_test(formats_test SOURCES scenario_yaml_test.cpp identified_robot_file_test.cpp hardening_test.cpp
  LIBS formtune::formats formtune::presets)
