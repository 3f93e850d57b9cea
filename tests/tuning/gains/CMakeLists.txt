formtune_add_test(formtune_tuning_gains_test
  SOURCES tuning_test.cpp tune_cli_test.cpp
  LIBS formtune::tuning)
