# `cmake --install build --prefix P`: the program, the libraries (static,
# position-independent), the public headers under P/include/formtune/<layer>/
# and the CMake package formtune (docs/embedding.md):
#
#   find_package(formtune 0.3 REQUIRED)                          # every component
#   find_package(formtune 0.3 REQUIRED COMPONENTS controllers)   # Eigen only
#   target_link_libraries(robot PRIVATE formtune::controllers)
#
# Components and the packages their link interfaces need (the layers of
# docs/architecture.md; the reports are the program's and not installed):
#   controllers             formtune::models, formtune::controllers   Eigen3
#   simulation              formtune::simulation                      + Threads, SUNDIALS
#   formats                 formtune::formats (+ presets): scenarios,  + yaml-cpp, nlohmann_json
#                           controller and robot files, results
#   tuning                  formtune::tuning                          + NLopt (and MPI if built with it)
#   tuning_formats          formtune::tuning_formats: tuning and sweep files, histories
#   identification          formtune::identification                  + Ceres (controllers only)
#   identification_formats  formtune::identification_formats: logs, robot files, results
# Each component is its own export file, so a robot-side project that asks
# only for `controllers` never looks for the others' packages.
include(CMakePackageConfigHelpers)

set(FORMTUNE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/formtune)

# Export names (formtune::<name>) and position-independent code, so that a
# shared library or a Python module can link the static libraries. Without
# semantic interposition -fPIC code keeps inlining across a library's own
# functions (the control step's speed stays what it is without -fPIC).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-fno-semantic-interposition FORMTUNE_HAS_NO_SEMANTIC_INTERPOSITION)
set(FORMTUNE_COMPONENT_controllers formtune_models formtune_controllers)
set(FORMTUNE_COMPONENT_simulation formtune_simulation)
set(FORMTUNE_COMPONENT_formats formtune_presets formtune_formats)
set(FORMTUNE_COMPONENT_tuning formtune_tuning)
set(FORMTUNE_COMPONENT_tuning_formats formtune_tuning_formats)
set(FORMTUNE_COMPONENT_identification formtune_identification)
set(FORMTUNE_COMPONENT_identification_formats formtune_identification_formats)
set(FORMTUNE_COMPONENTS controllers simulation formats tuning tuning_formats identification
  identification_formats)
set(FORMTUNE_INSTALLED_COMPONENTS "")
foreach(component IN LISTS FORMTUNE_COMPONENTS)
  set(targets "")
  foreach(target IN LISTS FORMTUNE_COMPONENT_${component})
    if(TARGET ${target})
      list(APPEND targets ${target})
      string(REPLACE "formtune_" "" export_name ${target})
      set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
      get_target_property(type ${target} TYPE)
      if(NOT type STREQUAL "INTERFACE_LIBRARY")
        set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
        if(FORMTUNE_HAS_NO_SEMANTIC_INTERPOSITION)
          target_compile_options(${target} PRIVATE -fno-semantic-interposition)
        endif()
      endif()
    endif()
  endforeach()
  if(targets)
    list(APPEND FORMTUNE_INSTALLED_COMPONENTS ${component})
    install(TARGETS ${targets} EXPORT formtune-${component}-targets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(EXPORT formtune-${component}-targets NAMESPACE formtune::
      DESTINATION ${FORMTUNE_INSTALL_CMAKEDIR})
  endif()
endforeach()

# The program, also as the imported executable formtune::formtune.
install(TARGETS formtune EXPORT formtune-program-targets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT formtune-program-targets NAMESPACE formtune:: DESTINATION ${FORMTUNE_INSTALL_CMAKEDIR})

# Public headers: every installed layer's *.hpp, not its detail/ folder (the
# internals, some of which include SUNDIALS' or Ceres' headers), not the
# reports', the program's or the tests'.
foreach(layer_dir IN ITEMS models:models controllers:src/controllers simulation:src/simulation
        formats:src/formats tuning/gains:tuning/gains tuning/identification:tuning/identification)
  string(REPLACE ":" ";" layer_dir ${layer_dir})
  list(GET layer_dir 0 layer)
  list(GET layer_dir 1 dir)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${dir})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/formtune/${layer}
      FILES_MATCHING PATTERN "*.hpp" PATTERN detail EXCLUDE)
  endif()
endforeach()
install(FILES ${FORMTUNE_BUILD_INCLUDE_DIR}/formtune/version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/formtune)

set(FORMTUNE_WITH_MPI_INSTALLED ${FORMTUNE_MPI_ENABLED})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/formtuneConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/formtuneConfig.cmake
  INSTALL_DESTINATION ${FORMTUNE_INSTALL_CMAKEDIR})
# 0.x: a minor release may change the API (semantic versioning before 1.0),
# so `find_package(formtune 0.3)` accepts 0.3.z only; from 1.0 on this
# becomes SameMajorVersion.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/formtuneConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/formtuneConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/formtuneConfigVersion.cmake
  DESTINATION ${FORMTUNE_INSTALL_CMAKEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/formtune)
