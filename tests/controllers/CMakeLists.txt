formtune_add_test(controllers_test SOURCES cascade_test.cpp LIBS formtune::controllers)
# Its own binary: it replaces the global operator new to count allocations.
formtune_add_test(control_step_alloc_test SOURCES control_step_alloc_test.cpp LIBS formtune::controllers)
formtune_add_test(closed_form_solve_test SOURCES closed_form_solve_test.cpp LIBS formtune::controllers)
