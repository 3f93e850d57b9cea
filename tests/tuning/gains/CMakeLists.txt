formtune_add_test(formtune_tuning_gains_test
  SOURCES tuning_test.cpp tune_cli_test.cpp resume_test.cpp sweep_test.cpp mpi_test.cpp hardening_test.cpp
    bound_and_spread_test.cpp
  LIBS formtune::tuning)
# The exact gradient of the cost, gradient chains and `formtune gradient`.
formtune_add_test(formtune_gradient_test
  SOURCES gradient_test.cpp gradient_cli_test.cpp
  LIBS formtune::tuning)
# tune --report: report.md and the figures
formtune_add_test(formtune_tuning_report_test
  SOURCES tuning_report_test.cpp
  LIBS formtune::tuning)
# mpirun tests when the library is built with MPI.
get_property(formtune_mpiexec GLOBAL PROPERTY FORMTUNE_MPIEXEC)
if(formtune_mpiexec)
  target_compile_definitions(formtune_tuning_gains_test PRIVATE FORMTUNE_MPIEXEC="${formtune_mpiexec}")
endif()
