# The installed package and the controller file through the program. The
# package test installs the build tree into a temporary prefix and builds
# consumer projects against it: a Release build without sanitizers (the
# consumers would not link the sanitizer runtime).
if(NOT FORMTUNE_SANITIZE)
  formtune_add_test(package_test SOURCES package_test.cpp LIBS formtune::formats)
  target_compile_definitions(package_test PRIVATE
    FORMTUNE_BUILD_DIR="${PROJECT_BINARY_DIR}"
    FORMTUNE_CMAKE_COMMAND="${CMAKE_COMMAND}"
    FORMTUNE_CXX_COMPILER="${CMAKE_CXX_COMPILER}"
    FORMTUNE_CXX_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER}")
  # Everything cmake --install copies must be built first.
  foreach(installed IN ITEMS formtune_controllers formtune_simulation formtune_formats
          formtune_presets formtune_tuning formtune_tuning_formats formtune_identification
          formtune_identification_formats)
    if(TARGET ${installed})
      add_dependencies(package_test ${installed})
    endif()
  endforeach()
endif()
formtune_add_test(controller_file_cli_test SOURCES controller_file_cli_test.cpp LIBS formtune::formats)
