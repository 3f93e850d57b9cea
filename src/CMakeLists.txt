# The numeric layers of docs/architecture.md: models ← controllers ←
# simulation (← tuning, in tuning/). No file format, report or figure here
# (src/formats, src/reports); libraries never print or exit: the program
# (src/cli) and the Python module do the I/O.

# The cascade laws and the sampled controller: models and Eigen only, so that
# a robot's own code can link it (formtune::controllers).
add_library(formtune_controllers
  controllers/cascade.cpp
  controllers/sampled_controller.cpp
  controllers/vector_math.cpp
)
add_library(formtune::controllers ALIAS formtune_controllers)
target_link_libraries(formtune_controllers PUBLIC formtune::models)
# glibc's vector math library (libmvec, glibc >= 2.35 on x86-64) for the
# control step's sin, cos and tanh (controllers/vector_math.hpp); without it
# the scalar std:: functions.
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_LIBRARIES mvec)
check_cxx_source_compiles([=[
#include <immintrin.h>
extern "C" __m128d _ZGVbN2v_tanh(__m128d);
extern "C" __attribute__((target("avx2"))) __m256d _ZGVdN4v_tanh(__m256d);
__attribute__((target("avx2"))) __m256d four(__m256d x) { return _ZGVdN4v_tanh(x); }
int main() { return _mm_cvtsd_f64(_ZGVbN2v_tanh(_mm_set1_pd(0.5))) > 0.0 ? 0 : 1; }
]=] FORMTUNE_HAVE_LIBMVEC)
unset(CMAKE_REQUIRED_LIBRARIES)
if(FORMTUNE_HAVE_LIBMVEC)
  target_compile_definitions(formtune_controllers PRIVATE FORMTUNE_HAVE_LIBMVEC)
  target_link_libraries(formtune_controllers PUBLIC mvec)
endif()

# The closed loop (CVODES continuous mode, the sampled loop), scenarios as
# data, the exact gradient's sensitivities and the paper study's runs.
add_library(formtune_simulation
  simulation/scenario.cpp
  simulation/simulator.cpp
  simulation/continuous_control.cpp
  simulation/sensitivity.cpp
  simulation/fixed_dense_solver.cpp
  simulation/fixed_size_ops.cpp
  simulation/sampled_plant.cpp
  simulation/reproduce.cpp
)
add_library(formtune::simulation ALIAS formtune_simulation)
target_link_libraries(formtune_simulation
  PUBLIC formtune::controllers Threads::Threads
  PRIVATE SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
    SUNDIALS::sunlinsoldense_shared)
# The continuous mode's AD uses ceres::Jet, a header-only template: Ceres's
# headers, not its library, so that consumers of formtune::simulation do not
# need Ceres.
target_include_directories(formtune_simulation PRIVATE
  $<TARGET_PROPERTY:Ceres::ceres,INTERFACE_INCLUDE_DIRECTORIES>)
