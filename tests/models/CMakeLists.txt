formtune_add_test(models_test SOURCES formation_test.cpp reference_test.cpp errors_test.cpp waypoint_path_test.cpp
  LIBS formtune::models)
formtune_add_test(virtual_structure_test SOURCES virtual_structure_test.cpp LIBS formtune::models)
