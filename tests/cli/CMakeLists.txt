# The program's commands (src/cli): <command>_test.cpp runs `formtune <command>`,
# option_checks_test.cpp the options' checks, interrupt_test.cpp Ctrl-C;
# cli_test.cpp what holds across commands (exit statuses, faults, outputs).
formtune_add_test(cli_test SOURCES cli_test.cpp simulate_command_test.cpp option_checks_test.cpp
    interrupt_test.cpp
  LIBS formtune::reports formtune::presets)
# The commands of the parts (FORMTUNE_SKIP_PARTS): built with them only.
if(TARGET formtune::tuning_formats)
  formtune_add_test(tune_command_test SOURCES tune_command_test.cpp sweep_command_test.cpp
    LIBS formtune::reports)
  # `formtune gradient` and the gradient chains of tune.
  formtune_add_test(gradient_command_test SOURCES gradient_command_test.cpp
    LIBS formtune::tuning_formats)
endif()
if(TARGET formtune::identification_formats)
  # `formtune excite`, `identify` and `log from-poses` end to end.
  formtune_add_test(identify_command_test SOURCES identify_command_test.cpp
    excite_command_test.cpp LIBS formtune::identification_formats)
endif()
