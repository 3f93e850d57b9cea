# What fits numbers to a cost: gain tuning (NLopt) and identification (Ceres).
# Each capability owns its subdirectory. FORMTUNE_SKIP_PARTS (a developer's
# switch, empty by default) leaves parts out of a build.
set(FORMTUNE_SKIP_PARTS "" CACHE STRING "Parts to leave out (gains;identification)")
foreach(part IN ITEMS gains identification)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt AND NOT part IN_LIST FORMTUNE_SKIP_PARTS)
    add_subdirectory(${part})
  endif()
endforeach()
