# Header-only models templated on the scalar type (double for the integrators,
# ceres::Jet where a caller differentiates them): Eigen is all they need.
add_library(formtune_models INTERFACE)
add_library(formtune::models ALIAS formtune_models)
set_target_properties(formtune_models PROPERTIES EXPORT_NAME models)
target_include_directories(formtune_models INTERFACE ${FORMTUNE_INCLUDES})
target_link_libraries(formtune_models INTERFACE Eigen3::Eigen)

# The scenario presets are compiled into the program so that `paper-exp1` resolves
# by name from any working directory.
file(GLOB FORMTUNE_PRESET_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/presets/*.yaml)
set(FORMTUNE_PRESET_ENTRIES "")
foreach(preset_file IN LISTS FORMTUNE_PRESET_FILES)
  get_filename_component(preset_name ${preset_file} NAME_WE)
  file(READ ${preset_file} preset_text)
  string(APPEND FORMTUNE_PRESET_ENTRIES "    {\"${preset_name}\", R\"formtune_preset(${preset_text})formtune_preset\"},\n")
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FORMTUNE_PRESET_FILES})
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/presets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/presets.cpp @ONLY)
add_library(formtune_presets STATIC ${CMAKE_CURRENT_BINARY_DIR}/presets.cpp)
add_library(formtune::presets ALIAS formtune_presets)
set_target_properties(formtune_presets PROPERTIES EXPORT_NAME presets POSITION_INDEPENDENT_CODE ON)
target_include_directories(formtune_presets PUBLIC ${FORMTUNE_INCLUDES})
