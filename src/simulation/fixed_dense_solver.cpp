#include "formtune/simulation/detail/fixed_dense_solver.hpp"

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <array>
#include <cmath>
#include <memory>
#include <utility>

#include "formtune/models/errors.hpp"

namespace formtune::detail {

namespace {

constexpr int N = kFixedDenseSize;

struct Content {
  std::array<sunindextype, N> pivots{};
  sunindextype last_flag = 0;
};

Content& content(SUNLinearSolver S) noexcept { return *static_cast<Content*>(S->content); }

// The solver's operations, which SUNDIALS calls: none can throw (noexcept
// says so, and would end the program rather than unwind through CVODES).
SUNLinearSolver_Type get_type(SUNLinearSolver) noexcept { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID get_id(SUNLinearSolver) noexcept { return SUNLINEARSOLVER_CUSTOM; }

int initialize(SUNLinearSolver S) noexcept {
  content(S).last_flag = 0;
  return SUNLS_SUCCESS;
}

bool fits(SUNMatrix A) noexcept {
  return SUNMatGetID(A) == SUNMATRIX_DENSE && SUNDenseMatrix_Rows(A) == N &&
         SUNDenseMatrix_Columns(A) == N;
}

int setup(SUNLinearSolver S, SUNMatrix A) noexcept {
  if (!fits(A)) return content(S).last_flag = SUNLS_ILL_INPUT;
  content(S).last_flag = fixed_lu_factor(SUNDenseMatrix_Data(A), content(S).pivots.data());
  return content(S).last_flag > 0 ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
}

int solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype /*tol*/) noexcept {
  if (!fits(A) || N_VGetLength(x) != N) return content(S).last_flag = SUNLS_ILL_INPUT;
  N_VScale(1.0, b, x);
  fixed_lu_solve(SUNDenseMatrix_Data(A), content(S).pivots.data(), N_VGetArrayPointer(x));
  content(S).last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

sunindextype last_flag(SUNLinearSolver S) noexcept { return content(S).last_flag; }

int space(SUNLinearSolver, long* lenrw, long* leniw) noexcept {
  *lenrw = 0;
  *leniw = N + 1;
  return SUNLS_SUCCESS;
}

int free_solver(SUNLinearSolver S) noexcept {
  if (!S) return SUNLS_SUCCESS;
  delete static_cast<Content*>(S->content);
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

}  // namespace

sunindextype fixed_lu_factor(double* a, sunindextype* p) {
  for (int k = 0; k < N; ++k) {
    double* col_k = a + k * N;
    int l = k;  // the first row with the largest |a_ik|, i >= k
    for (int i = k + 1; i < N; ++i)
      if (std::abs(col_k[i]) > std::abs(col_k[l])) l = i;
    p[k] = l;
    if (col_k[l] == 0.0) return k + 1;
    if (l != k)
      for (int j = 0; j < N; ++j) std::swap(a[j * N + l], a[j * N + k]);
    const double reciprocal = 1.0 / col_k[k];
    for (int i = k + 1; i < N; ++i) col_k[i] *= reciprocal;
    for (int j = k + 1; j < N; ++j) {
      double* col_j = a + j * N;
      const double a_kj = col_j[k];
      if (a_kj == 0.0) continue;
      for (int i = k + 1; i < N; ++i) col_j[i] -= a_kj * col_k[i];
    }
  }
  return 0;
}

void fixed_lu_solve(const double* a, const sunindextype* p, double* b) {
  for (int k = 0; k < N; ++k)
    if (p[k] != k) std::swap(b[k], b[p[k]]);
  for (int k = 0; k < N - 1; ++k) {
    const double* col_k = a + k * N;
    for (int i = k + 1; i < N; ++i) b[i] -= col_k[i] * b[k];
  }
  for (int k = N - 1; k > 0; --k) {
    const double* col_k = a + k * N;
    b[k] /= col_k[k];
    for (int i = 0; i < k; ++i) b[i] -= col_k[i] * b[k];
  }
  b[0] /= a[0];
}

SUNLinearSolver make_fixed_dense_solver(SUNContext context) {
  // The content first: if its allocation throws, there is no solver to leak.
  auto owned = std::make_unique<Content>();
  SUNLinearSolver S = SUNLinSolNewEmpty(context);
  if (!S) throw RunFailure("CVODES: out of memory");
  S->ops->gettype = get_type;
  S->ops->getid = get_id;
  S->ops->initialize = initialize;
  S->ops->setup = setup;
  S->ops->solve = solve;
  S->ops->lastflag = last_flag;
  S->ops->space = space;
  S->ops->free = free_solver;
  S->content = owned.release();
  return S;
}

}  // namespace formtune::detail
