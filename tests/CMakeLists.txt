# GoogleTest suites, mirroring the source tree; all run through ctest.
# The rule (tests/README.md):
#   tests/<layer path>/<source file stem>_test.cpp tests that source file
#     (tests/formats/yaml_reader_test.cpp: src/formats/yaml_reader.cpp;
#     tests/tuning/gains/sweep_test.cpp: tuning/gains/sweep.cpp; a command's
#     tests/cli/<command>_test.cpp: src/cli/<command>_command.cpp);
#   tests/fixtures/ holds the fixtures shared by several test files;
#   tests/cli_helpers.hpp is the one way a test runs a program;
#   tests/allocation_counter.hpp goes in its own binary (it replaces operator new).
# A test of a part's code (FORMTUNE_SKIP_PARTS) is built when that part's
# target is: if(TARGET formtune::tuning_formats), if(TARGET formtune::identification_formats).
#   formtune_add_test(NAME sources... LIBS libs...)
function(formtune_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    FORMTUNE_PROGRAM="$<TARGET_FILE:formtune>"
    FORMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FORMTUNE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  if(NOT FORMTUNE_TEST_NO_PROGRAM)
    add_dependencies(${name} formtune)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(models)
add_subdirectory(controllers)
add_subdirectory(simulation)
add_subdirectory(formats)
add_subdirectory(reports)
add_subdirectory(cli)
add_subdirectory(package)
foreach(part IN ITEMS gains identification)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tuning/${part}/CMakeLists.txt AND NOT part IN_LIST FORMTUNE_SKIP_PARTS)
    add_subdirectory(tuning/${part})
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt AND FORMTUNE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# The layering of docs/architecture.md: which folder may include which.
find_program(FORMTUNE_LAYERS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(FORMTUNE_LAYERS_PYTHON)
  add_test(NAME layers COMMAND ${FORMTUNE_LAYERS_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
    ${PROJECT_SOURCE_DIR})
endif()

# Every example block of README.md and docs/*.md is what the program prints now
# (scripts/doc_examples.py regenerates them), and running them leaves `git status` clean.
find_program(FORMTUNE_DOC_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(FORMTUNE_DOC_PYTHON AND NOT FORMTUNE_TEST_NO_PROGRAM)
  add_test(NAME doc_examples COMMAND ${FORMTUNE_DOC_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/doc_examples.py --check)
  set_tests_properties(doc_examples PROPERTIES TIMEOUT 900
    ENVIRONMENT "FORMTUNE_PROGRAM=$<TARGET_FILE:formtune>")
endif()
