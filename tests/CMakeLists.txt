# GoogleTest suites, mirroring the source tree; all run through ctest.
#   formtune_add_test(NAME sources... LIBS libs...)
function(formtune_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    FORMTUNE_PROGRAM="$<TARGET_FILE:formtune>"
    FORMTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FORMTUNE_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  add_dependencies(${name} formtune)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(models)
add_subdirectory(controllers)
add_subdirectory(simulation)
add_subdirectory(io)
add_subdirectory(cli)
foreach(part IN ITEMS tuning/gains tuning/identification benchmarks)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
