# The file formats (src/formats): the scenario reader, the strict YAML reader
# (sizes, encodings, aliases), atomic files, locks and bounded inputs.
formtune_add_test(formats_test SOURCES scenario_yaml_test.cpp identified_robot_file_test.cpp
    waypoint_file_test.cpp
    yaml_reader_test.cpp atomic_file_test.cpp
  LIBS formtune::formats formtune::presets)
# The identification formats (the log CSV, the identified-robot YAML), built
# with the identification part only (FORMTUNE_SKIP_PARTS).
if(TARGET formtune::identification_formats)
  formtune_add_test(identification_formats_test SOURCES identification_log_test.cpp
      identified_robot_test.cpp
    LIBS formtune::identification_formats)
endif()
