formtune_add_test(simulation_test SOURCES simulator_test.cpp LIBS formtune::io)
