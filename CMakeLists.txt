cmake_minimum_required(VERSION 3.22)
project(formtune VERSION 0.3.0 DESCRIPTION "Gain tuning, identification and profiling for cascaded formation controllers" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries also link into the Python extension module (python/).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FORMTUNE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FORMTUNE_BUILD_BENCHMARKS "Build the Google Benchmark suite formtune_bench" ON)
option(FORMTUNE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FORMTUNE_WERROR "Treat warnings as errors" OFF)
option(FORMTUNE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang++; scripts/fuzz.sh)" OFF)

add_compile_options(-Wall -Wextra)
if(FORMTUNE_WERROR)
  add_compile_options(-Werror)
endif()
if(FORMTUNE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(FORMTUNE_FUZZ)
  # Every library instrumented for libFuzzer's coverage and checked by ASan
  # and UBSan; only the fuzz targets link the fuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency comes from Debian packages (scripts/install-deps.sh); nothing is downloaded.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# The program lands in build/formtune.
set(FORMTUNE_PROGRAM_DIR ${CMAKE_BINARY_DIR})

# Every public header is included as "formtune/<layer>/<file>.hpp", in this
# tree and once installed. In the build tree, include/formtune/<layer> links to
# the layer's source directory, so sources and consumers spell includes alike.
set(FORMTUNE_BUILD_INCLUDE_DIR ${CMAKE_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${FORMTUNE_BUILD_INCLUDE_DIR}/formtune)
foreach(layer_dir IN ITEMS models:models controllers:src/controllers simulation:src/simulation
        formats:src/formats reports:src/reports tuning:tuning)
  string(REPLACE ":" ";" layer_dir ${layer_dir})
  list(GET layer_dir 0 layer)
  list(GET layer_dir 1 dir)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${dir} ${FORMTUNE_BUILD_INCLUDE_DIR}/formtune/${layer} SYMBOLIC)
endforeach()
# formtune/version.hpp: the version of project() for the program and the package alike.
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in ${FORMTUNE_BUILD_INCLUDE_DIR}/formtune/version.hpp @ONLY)
include(GNUInstallDirs)
set(FORMTUNE_INCLUDES $<BUILD_INTERFACE:${FORMTUNE_BUILD_INCLUDE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# docs/architecture.md: the numeric layers, then the file formats and the
# reports above them, then the program (and the Python module, below).
add_subdirectory(models)
add_subdirectory(src)
add_subdirectory(tuning)
add_subdirectory(src/formats)
add_subdirectory(src/reports)
add_subdirectory(src/cli)

# docs/architecture.md: the numeric layers link no file format, report or
# figure code, on their interface or privately (scripts/check_layers.py, the
# `layers` test, checks their includes).
foreach(numeric IN ITEMS formtune_models formtune_controllers formtune_simulation formtune_tuning
        formtune_identification)
  if(NOT TARGET ${numeric})
    continue()
  endif()
  foreach(property IN ITEMS LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(linked ${numeric} ${property})
    foreach(library IN LISTS linked)
      if(library MATCHES "yaml-cpp|nlohmann_json|formtune(::|_)(formats|reports|presets|tuning_formats|identification_formats)")
        message(FATAL_ERROR "${numeric} links ${library}: numeric layers link no file format "
          "or report (docs/architecture.md)")
      endif()
    endforeach()
  endforeach()
endforeach()

# cmake --install: program, libraries, headers, formtuneConfig.cmake (cmake/FormtuneInstall.cmake).
include(cmake/FormtuneInstall.cmake)

if(FORMTUNE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(FORMTUNE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(FORMTUNE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()

# Python bindings `import formtune` (python/, docs/python.md): AUTO builds them
# when pybind11 and the Python 3 development files are found.
set(FORMTUNE_BUILD_PYTHON AUTO CACHE STRING "Build the Python module formtune: AUTO, ON or OFF")
set_property(CACHE FORMTUNE_BUILD_PYTHON PROPERTY STRINGS AUTO ON OFF)
if(NOT FORMTUNE_BUILD_PYTHON STREQUAL "OFF")
  add_subdirectory(python)
endif()
