// The continuous mode's Newton systems, 27 x 27: SUNDIALS' dense solver
// (SUNLinSol_Dense) against the fixed-size LU that replaced it
// (simulation/detail/fixed_dense_solver.hpp), same matrix, same results to the bit.
// Setup is CVODES's factorization of I - gamma J (every few steps, at most
// every 20 by default), Solve one Newton iteration's solve (one or more per
// step).
#include <benchmark/benchmark.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <random>

#include "formtune/simulation/detail/fixed_dense_solver.hpp"

namespace {

using formtune::detail::kFixedDenseSize;

struct System {
  explicit System(bool fixed) {
    SUNContext_Create(nullptr, &ctx);
    A = SUNDenseMatrix(kFixedDenseSize, kFixedDenseSize, ctx);
    M = SUNDenseMatrix(kFixedDenseSize, kFixedDenseSize, ctx);
    b = N_VNew_Serial(kFixedDenseSize, ctx);
    x = N_VNew_Serial(kFixedDenseSize, ctx);
    S = fixed ? formtune::detail::make_fixed_dense_solver(ctx) : SUNLinSol_Dense(b, A, ctx);
    std::mt19937_64 engine(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double* m = SUNDenseMatrix_Data(M);
    for (int j = 0; j < kFixedDenseSize; ++j)
      for (int i = 0; i < kFixedDenseSize; ++i)
        m[j * kFixedDenseSize + i] = (i == j ? 1.0 : 0.0) - 0.05 * u(engine);
    for (int i = 0; i < kFixedDenseSize; ++i) N_VGetArrayPointer(b)[i] = u(engine);
  }
  ~System() {
    SUNLinSolFree(S);
    N_VDestroy(x);
    N_VDestroy(b);
    SUNMatDestroy(M);
    SUNMatDestroy(A);
    SUNContext_Free(&ctx);
  }
  SUNContext ctx = nullptr;
  SUNMatrix A = nullptr, M = nullptr;
  N_Vector b = nullptr, x = nullptr;
  SUNLinearSolver S = nullptr;
};

void BM_NewtonSetup(benchmark::State& state, bool fixed) {
  System s(fixed);
  for (auto _ : state) {
    SUNMatCopy(s.M, s.A);
    benchmark::DoNotOptimize(SUNLinSolSetup(s.S, s.A));
  }
}

void BM_NewtonSolve(benchmark::State& state, bool fixed) {
  System s(fixed);
  SUNMatCopy(s.M, s.A);
  SUNLinSolSetup(s.S, s.A);
  for (auto _ : state) {
    benchmark::DoNotOptimize(SUNLinSolSolve(s.S, s.A, s.x, s.b, 0.0));
    benchmark::ClobberMemory();
  }
}

}  // namespace

BENCHMARK_CAPTURE(BM_NewtonSetup, sundials_dense, false);
BENCHMARK_CAPTURE(BM_NewtonSetup, fixed_27, true);
BENCHMARK_CAPTURE(BM_NewtonSolve, sundials_dense, false);
BENCHMARK_CAPTURE(BM_NewtonSolve, fixed_27, true);
