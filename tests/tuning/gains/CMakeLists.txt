formtune_add_test(formtune_tuning_gains_test
  SOURCES tuning_test.cpp resume_test.cpp sweep_test.cpp mpi_test.cpp bound_and_spread_test.cpp
  LIBS formtune::reports)
# The exact gradient of the cost and gradient chains (`formtune gradient`:
# tests/cli/gradient_command_test.cpp).
formtune_add_test(formtune_gradient_test
  SOURCES gradient_test.cpp
  LIBS formtune::tuning_formats)
# mpirun tests when the library is built with MPI.
get_property(formtune_mpiexec GLOBAL PROPERTY FORMTUNE_MPIEXEC)
if(formtune_mpiexec)
  target_compile_definitions(formtune_tuning_gains_test PRIVATE FORMTUNE_MPIEXEC="${formtune_mpiexec}")
endif()
# An exception in the tuner's objective reaches the caller after NLopt returns,
# and the stage's optimizers are destroyed (simulation/c_boundary.hpp). Its
# own binary: it wraps NLopt's functions at link time to see an exception
# cross nlopt_optimize and to count the optimizers alive.
if(TARGET NLopt::nlopt)
  set(formtune_test_nlopt NLopt::nlopt)
else()
  set(formtune_test_nlopt NLopt::nlopt_cxx)
endif()
formtune_add_test(tuner_boundary_test SOURCES tuner_boundary_test.cpp
  LIBS formtune::tuning_formats ${formtune_test_nlopt})
target_link_options(tuner_boundary_test PRIVATE
  "LINKER:--wrap=nlopt_create,--wrap=nlopt_destroy,--wrap=nlopt_optimize")
