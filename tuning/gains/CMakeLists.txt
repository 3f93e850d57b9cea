# formtune_tuning: automated gain tuning with NLopt, exact gradients, sweeps
# and MPI: numeric only (the tuning and sweep files and histories are
# src/formats', the reports src/reports').
# The top level's find_package(NLopt) loads either NLopt config (C or C++);
# the tuner uses the C API, which both libraries export.
if(TARGET NLopt::nlopt)
  set(FORMTUNE_NLOPT_TARGET NLopt::nlopt)
else()
  set(FORMTUNE_NLOPT_TARGET NLopt::nlopt_cxx)
endif()
add_library(formtune_tuning
  tuning_problem.cpp
  gain_space.cpp
  cost.cpp
  tuner.cpp
  resume.cpp
  sweep.cpp
  distributed.cpp
  gradient.cpp
)
add_library(formtune::tuning ALIAS formtune_tuning)
target_link_libraries(formtune_tuning PUBLIC formtune::simulation
  PRIVATE ${FORMTUNE_NLOPT_TARGET} Threads::Threads)

# MPI (docs/cluster.md): an optional build feature, on by default
# when an MPI implementation is found (Debian: openmpi-bin libopenmpi-dev).
# FORMTUNE_WITH_MPI: AUTO (the default: ON when MPI is found, decided at
# every configure), ON (MPI required) or OFF.
set(FORMTUNE_WITH_MPI AUTO CACHE STRING "Spread tuning evaluations over MPI ranks: AUTO, ON or OFF")
set_property(CACHE FORMTUNE_WITH_MPI PROPERTY STRINGS AUTO ON OFF)
if(NOT FORMTUNE_WITH_MPI STREQUAL "OFF")
  find_package(MPI COMPONENTS CXX QUIET)
endif()
set(FORMTUNE_MPI_ENABLED OFF)
if(FORMTUNE_WITH_MPI STREQUAL "AUTO")
  set(FORMTUNE_MPI_ENABLED ${MPI_CXX_FOUND})
elseif(FORMTUNE_WITH_MPI)
  set(FORMTUNE_MPI_ENABLED ON)
endif()
if(FORMTUNE_MPI_ENABLED)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "FORMTUNE_WITH_MPI is ON but no MPI was found (apt-get install openmpi-bin libopenmpi-dev)")
  endif()
  target_link_libraries(formtune_tuning PUBLIC MPI::MPI_CXX)
  target_compile_definitions(formtune_tuning PUBLIC FORMTUNE_WITH_MPI)
  set_property(GLOBAL PROPERTY FORMTUNE_MPIEXEC "${MPIEXEC_EXECUTABLE}")  # for the mpirun tests
  message(STATUS "formtune: MPI tuning enabled (${MPIEXEC_EXECUTABLE})")
else()
  message(STATUS "formtune: MPI tuning disabled")
endif()
