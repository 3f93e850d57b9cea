formtune_add_test(models_test SOURCES formation_test.cpp reference_test.cpp errors_test.cpp
  LIBS formtune::models)
