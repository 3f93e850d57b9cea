// The fixed-size LU behind the continuous mode's Newton systems
// (simulation/detail/fixed_dense_solver.hpp) against SUNDIALS' own dense solver:
// the same factors, pivots and solutions to the bit, on random matrices of
// the Newton systems' shape I - gamma J and on one that needs row swaps at
// every step; a singular matrix is reported as SUNDIALS reports it.
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstring>
#include <random>

#include "formtune/simulation/detail/fixed_dense_solver.hpp"

namespace formtune::detail {
namespace {

constexpr int N = kFixedDenseSize;

struct Sundials {
  Sundials() {
    SUNContext_Create(nullptr, &ctx);
    A = SUNDenseMatrix(N, N, ctx);
    B = SUNDenseMatrix(N, N, ctx);
    b = N_VNew_Serial(N, ctx);
    x = N_VNew_Serial(N, ctx);
    y = N_VNew_Serial(N, ctx);
    dense = SUNLinSol_Dense(b, A, ctx);
    fixed = make_fixed_dense_solver(ctx);
  }
  ~Sundials() {
    SUNLinSolFree(fixed);
    SUNLinSolFree(dense);
    N_VDestroy(y);
    N_VDestroy(x);
    N_VDestroy(b);
    SUNMatDestroy(B);
    SUNMatDestroy(A);
    SUNContext_Free(&ctx);
  }
  SUNContext ctx = nullptr;
  SUNMatrix A = nullptr, B = nullptr;
  N_Vector b = nullptr, x = nullptr, y = nullptr;
  SUNLinearSolver dense = nullptr, fixed = nullptr;
};

void expect_same_as_sundials(Sundials& s) {
  SUNMatCopy(s.A, s.B);
  ASSERT_EQ(SUNLinSolSetup(s.dense, s.A), SUNLS_SUCCESS);
  ASSERT_EQ(SUNLinSolSetup(s.fixed, s.B), SUNLS_SUCCESS);
  EXPECT_EQ(std::memcmp(SUNDenseMatrix_Data(s.A), SUNDenseMatrix_Data(s.B), sizeof(double) * N * N),
            0);
  ASSERT_EQ(SUNLinSolSolve(s.dense, s.A, s.x, s.b, 0.0), SUNLS_SUCCESS);
  ASSERT_EQ(SUNLinSolSolve(s.fixed, s.B, s.y, s.b, 0.0), SUNLS_SUCCESS);
  EXPECT_EQ(std::memcmp(N_VGetArrayPointer(s.x), N_VGetArrayPointer(s.y), sizeof(double) * N), 0);
}

TEST(FixedDenseSolver, FactorsAndSolvesBitForBitAsSundials) {
  Sundials s;
  std::mt19937_64 engine(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    // I - gamma J with a dense J, as CVODES forms it, and sparse rows like the loop's.
    const double gamma = 0.01 * (trial + 1);
    double* a = SUNDenseMatrix_Data(s.A);
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i)
        a[j * N + i] = (i == j ? 1.0 : 0.0) - gamma * (u(engine) > 0.3 ? u(engine) : 0.0);
    for (int i = 0; i < N; ++i) N_VGetArrayPointer(s.b)[i] = u(engine);
    expect_same_as_sundials(s);
  }
}

TEST(FixedDenseSolver, PivotsAsSundialsDoes) {
  Sundials s;
  // Largest entries below the diagonal: a row swap at every step.
  double* a = SUNDenseMatrix_Data(s.A);
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i)
      a[j * N + i] = 1.0 / (1.0 + i + j) + (i == (j + 1) % N ? 10.0 : 0.0);
  for (int i = 0; i < N; ++i) N_VGetArrayPointer(s.b)[i] = i - 13.0;
  expect_same_as_sundials(s);
}

TEST(FixedDenseSolver, ReportsASingularMatrixLikeSundials) {
  Sundials s;
  SUNMatZero(s.A);
  for (int i = 0; i < N; ++i) SUNDenseMatrix_Data(s.A)[i * N + i] = i == 4 ? 0.0 : 1.0;
  SUNMatCopy(s.A, s.B);
  EXPECT_EQ(SUNLinSolSetup(s.dense, s.A), SUNLS_LUFACT_FAIL);
  EXPECT_EQ(SUNLinSolSetup(s.fixed, s.B), SUNLS_LUFACT_FAIL);
  EXPECT_EQ(SUNLinSolLastFlag(s.fixed), SUNLinSolLastFlag(s.dense));
  EXPECT_EQ(SUNLinSolLastFlag(s.fixed), 5);
}

}  // namespace
}  // namespace formtune::detail
