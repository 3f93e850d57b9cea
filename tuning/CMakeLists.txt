# What fits numbers to a cost: gain tuning (NLopt) and identification (Ceres).
# Each capability owns its subdirectory.
foreach(part IN ITEMS gains identification)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
