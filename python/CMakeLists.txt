# The Python module `import formtune` (docs/python.md): the package
# python/formtune/ (pure Python: result classes, docstrings, stubs) and the
# compiled extension formtune._formtune (pybind11 from Debian), which links
# the same static libraries as the program, so every number is the program's.
#
# FORMTUNE_BUILD_PYTHON (root CMakeLists.txt): AUTO builds the module when
# pybind11 and the Python 3 development files are found, ON requires them.
# The interpreter: Python3_EXECUTABLE if given, else Debian's /usr/bin/python3
# (where python3-numpy, python3-pytest and python3-pybind11 are installed),
# not whichever python3 comes first on PATH.
if(FORMTUNE_SANITIZE)
  # An ASan-instrumented module cannot load into an uninstrumented interpreter.
  message(STATUS "formtune: Python module not built (FORMTUNE_SANITIZE)")
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
if(FORMTUNE_BUILD_PYTHON STREQUAL "ON")
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
else()
  find_package(Python3 QUIET COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(NOT Python3_FOUND OR NOT pybind11_FOUND)
    message(STATUS "formtune: Python module not built (needs python3-dev and pybind11-dev)")
    return()
  endif()
endif()
message(STATUS "formtune: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")

# The package is assembled in build/python/formtune: the extension is built
# there and the pure-Python files are copied beside it, so that
# PYTHONPATH=build/python imports the build tree's module.
set(FORMTUNE_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "")
set(FORMTUNE_PYTHON_PACKAGE_DIR ${FORMTUNE_PYTHON_DIR}/formtune)

# module.cpp registers the parts: simulate.cpp, tune.cpp and identify.cpp
# (where the libraries are built), sampled.cpp; run_control.cpp is the GIL and
# Ctrl-C machinery, arguments.cpp and convert.cpp the argument conversions.
pybind11_add_module(_formtune MODULE
  module.cpp
  arguments.cpp
  convert.cpp
  run_control.cpp
  simulate.cpp
)
# Tuning and identification, where the libraries are built (FORMTUNE_PYTHON_*
# below tell module.cpp to register them).
if(TARGET formtune_tuning)
  target_sources(_formtune PRIVATE tune.cpp)
endif()
if(TARGET formtune_identification)
  target_sources(_formtune PRIVATE identify.cpp)
endif()
# The sampled controller and the steppable plant, where the libraries have them.
if(EXISTS ${PROJECT_SOURCE_DIR}/src/controllers/sampled_controller.hpp AND
   EXISTS ${PROJECT_SOURCE_DIR}/src/simulation/sampled_plant.hpp)
  target_sources(_formtune PRIVATE sampled.cpp)
  target_compile_definitions(_formtune PRIVATE FORMTUNE_PYTHON_SAMPLED)
endif()
target_include_directories(_formtune PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The file formats (the module reads and writes the program's files) over the
# numeric layers; no reports.
target_link_libraries(_formtune PRIVATE formtune::formats formtune::presets
  $<TARGET_NAME_IF_EXISTS:formtune_tuning_formats>
  $<TARGET_NAME_IF_EXISTS:formtune_identification_formats>)
target_compile_definitions(_formtune PRIVATE
  $<$<TARGET_EXISTS:formtune_tuning>:FORMTUNE_PYTHON_TUNING>
  $<$<TARGET_EXISTS:formtune_identification>:FORMTUNE_PYTHON_IDENTIFICATION>)
set_target_properties(_formtune PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${FORMTUNE_PYTHON_PACKAGE_DIR})

file(GLOB FORMTUNE_PYTHON_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/formtune/*.py ${CMAKE_CURRENT_SOURCE_DIR}/formtune/*.pyi
  ${CMAKE_CURRENT_SOURCE_DIR}/formtune/py.typed)
set(FORMTUNE_PYTHON_COPIES "")
foreach(source IN LISTS FORMTUNE_PYTHON_SOURCES)
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${FORMTUNE_PYTHON_PACKAGE_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${FORMTUNE_PYTHON_PACKAGE_DIR}/${name}
    DEPENDS ${source} VERBATIM)
  list(APPEND FORMTUNE_PYTHON_COPIES ${FORMTUNE_PYTHON_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(formtune_python_files ALL DEPENDS ${FORMTUNE_PYTHON_COPIES})
# `cmake --build build --target formtune_python` builds the whole package.
add_custom_target(formtune_python ALL DEPENDS _formtune formtune_python_files)

# The pytest suite (tests/python) as one ctest test, with the program and the
# build tree's package.
if(FORMTUNE_BUILD_TESTS)
  add_test(NAME python_pytest
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_pytest PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${FORMTUNE_PYTHON_DIR};FORMTUNE_PROGRAM=$<TARGET_FILE:formtune>;FORMTUNE_SOURCE_DIR=${PROJECT_SOURCE_DIR};FORMTUNE_DATA_DIR=${PROJECT_SOURCE_DIR}/data;PYTHONDONTWRITEBYTECODE=1")
endif()
