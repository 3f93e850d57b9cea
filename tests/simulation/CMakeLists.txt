formtune_add_test(simulation_test SOURCES simulator_test.cpp sampled_plant_test.cpp
  command_delay_test.cpp anti_windup_test.cpp parallel_for_test.cpp formation_loop_test.cpp
  LIBS formtune::formats)
# The contract of every cascade in both modes: gradient against finite
# differences, no allocation in the step, the simulator's numbers. Its own
# binary: it replaces the global operator new to count allocations.
formtune_add_test(cascade_contract_test SOURCES cascade_contract_test.cpp LIBS formtune::formats)
# Its own binary: it replaces the global operator new to count allocations.
formtune_add_test(closed_loop_alloc_test SOURCES closed_loop_alloc_test.cpp LIBS formtune::formats)
# The pieces the simulator, SampledPlant and the gradient's passes share, on
# double and on Jets (src/simulation/detail/).
formtune_add_test(closed_loop_shared_test SOURCES closed_loop_shared_test.cpp
  LIBS formtune::formats Ceres::ceres)
formtune_add_test(dormand_prince_test SOURCES dormand_prince_test.cpp LIBS formtune::formats)
# IAE and ITAE from the signed integrals against closed forms.
formtune_add_test(absolute_integrals_test SOURCES absolute_integrals_test.cpp LIBS formtune::formats)
# The exact derivatives of the metrics against finite differences.
formtune_add_test(sensitivity_test SOURCES sensitivity_test.cpp LIBS formtune::formats)
# The fixed-size LU of the continuous mode against SUNDIALS' dense solver.
formtune_add_test(fixed_dense_solver_test SOURCES fixed_dense_solver_test.cpp
  LIBS formtune::formats SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared
    SUNDIALS::nvecserial_shared)
# The fixed-size vector and matrix operations against SUNDIALS' serial and dense ones.
formtune_add_test(fixed_size_ops_test SOURCES fixed_size_ops_test.cpp
  LIBS formtune::formats SUNDIALS::sunmatrixdense_shared SUNDIALS::nvecserial_shared)
# Exceptions in CVODES callbacks reach the caller after CVode returns, and a
# half-built CVODES problem frees what it had (simulation/c_boundary.hpp).
# Its own binary: it replaces operator new to fail allocations, and wraps
# SUNDIALS functions at link time to see an exception cross CVode, to fail
# CVodeCreate and to count what is alive.
formtune_add_test(cvodes_boundary_test SOURCES cvodes_boundary_test.cpp
  LIBS formtune::formats SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared)
target_link_options(cvodes_boundary_test PRIVATE
  "LINKER:--wrap=CVode,--wrap=CVodeCreate,--wrap=SUNContext_Create,--wrap=SUNContext_Free"
  "LINKER:--wrap=N_VNew_Serial,--wrap=N_VDestroy,--wrap=SUNLinSolNewEmpty,--wrap=SUNLinSolFreeEmpty")
