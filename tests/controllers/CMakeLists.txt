# The continuous-mode control step (its AD derivative) is in the simulation
# layer, so the tests that compare against it link formtune::simulation.
formtune_add_test(controllers_test SOURCES cascade_test.cpp gains_test.cpp sampled_controller_test.cpp
  LIBS formtune::formats Ceres::ceres)
# Its own binary: it replaces the global operator new to count allocations.
formtune_add_test(control_step_alloc_test SOURCES control_step_alloc_test.cpp LIBS formtune::formats)
formtune_add_test(closed_form_solve_test SOURCES closed_form_solve_test.cpp
  LIBS formtune::formats Ceres::ceres)
formtune_add_test(vector_math_test SOURCES vector_math_test.cpp LIBS formtune::controllers Ceres::ceres)
