#include "formtune/simulation/detail/fixed_size_ops.hpp"

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>

#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/simulation/detail/fixed_dense_solver.hpp"

namespace formtune::detail {

namespace {

// ---------------------------------------------------------------------------
// Vectors: each operation is SUNDIALS 6's N_V*_Serial with NV_LENGTH_S
// replaced by N (same expressions, same special cases, same order). SUNDIALS
// calls every operation here: none can throw (noexcept says so, and would
// end the program rather than unwind through CVODES).

inline double* data(N_Vector v) noexcept { return NV_DATA_S(v); }

template <int N>
struct VectorOps {
  static void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) noexcept {
    const double* xd = data(x);
    const double* yd = data(y);
    double* zd = data(z);
    if (b == 1.0 && z == y) return axpy(a, xd, zd);
    if (a == 1.0 && z == x) return axpy(b, yd, zd);
    if (a == 1.0 && b == 1.0) {
      for (int i = 0; i < N; ++i) zd[i] = xd[i] + yd[i];
      return;
    }
    if (a == 1.0 && b == -1.0) {
      for (int i = 0; i < N; ++i) zd[i] = xd[i] - yd[i];
      return;
    }
    if (a == -1.0 && b == 1.0) {
      for (int i = 0; i < N; ++i) zd[i] = yd[i] - xd[i];
      return;
    }
    if (a == 1.0) {  // SUNDIALS' VLin1(b, y, x)
      for (int i = 0; i < N; ++i) zd[i] = (b * yd[i]) + xd[i];
      return;
    }
    if (b == 1.0) {  // VLin1(a, x, y)
      for (int i = 0; i < N; ++i) zd[i] = (a * xd[i]) + yd[i];
      return;
    }
    if (a == -1.0) {  // VLin2(b, y, x)
      for (int i = 0; i < N; ++i) zd[i] = (b * yd[i]) - xd[i];
      return;
    }
    if (b == -1.0) {  // VLin2(a, x, y)
      for (int i = 0; i < N; ++i) zd[i] = (a * xd[i]) - yd[i];
      return;
    }
    if (a == b) {  // VScaleSum: a (x + y), not a x + a y
      for (int i = 0; i < N; ++i) zd[i] = a * (xd[i] + yd[i]);
      return;
    }
    if (a == -b) {  // VScaleDiff
      for (int i = 0; i < N; ++i) zd[i] = a * (xd[i] - yd[i]);
      return;
    }
    for (int i = 0; i < N; ++i) zd[i] = (a * xd[i]) + (b * yd[i]);
  }

  /// y <- a x + y (SUNDIALS' Vaxpy_Serial).
  static void axpy(double a, const double* xd, double* yd) noexcept {
    if (a == 1.0) {
      for (int i = 0; i < N; ++i) yd[i] += xd[i];
    } else if (a == -1.0) {
      for (int i = 0; i < N; ++i) yd[i] -= xd[i];
    } else {
      for (int i = 0; i < N; ++i) yd[i] += a * xd[i];
    }
  }

  static void constant(double c, N_Vector z) noexcept {
    double* zd = data(z);
    for (int i = 0; i < N; ++i) zd[i] = c;
  }
  static void prod(N_Vector x, N_Vector y, N_Vector z) noexcept {
    const double* xd = data(x);
    const double* yd = data(y);
    double* zd = data(z);
    for (int i = 0; i < N; ++i) zd[i] = xd[i] * yd[i];
  }
  static void div(N_Vector x, N_Vector y, N_Vector z) noexcept {
    const double* xd = data(x);
    const double* yd = data(y);
    double* zd = data(z);
    for (int i = 0; i < N; ++i) zd[i] = xd[i] / yd[i];
  }
  static void scale(double c, N_Vector x, N_Vector z) noexcept {
    const double* xd = data(x);
    double* zd = data(z);
    if (z == x) {
      for (int i = 0; i < N; ++i) zd[i] *= c;
    } else if (c == 1.0) {
      for (int i = 0; i < N; ++i) zd[i] = xd[i];
    } else if (c == -1.0) {
      for (int i = 0; i < N; ++i) zd[i] = -xd[i];
    } else {
      for (int i = 0; i < N; ++i) zd[i] = c * xd[i];
    }
  }
  static void abs(N_Vector x, N_Vector z) noexcept {
    const double* xd = data(x);
    double* zd = data(z);
    for (int i = 0; i < N; ++i) zd[i] = std::fabs(xd[i]);
  }
  static void inv(N_Vector x, N_Vector z) noexcept {
    const double* xd = data(x);
    double* zd = data(z);
    for (int i = 0; i < N; ++i) zd[i] = 1.0 / xd[i];
  }
  static void add_const(N_Vector x, double b, N_Vector z) noexcept {
    const double* xd = data(x);
    double* zd = data(z);
    for (int i = 0; i < N; ++i) zd[i] = xd[i] + b;
  }
  static double max_norm(N_Vector x) noexcept {
    const double* xd = data(x);
    double max = 0.0;
    for (int i = 0; i < N; ++i)
      if (std::fabs(xd[i]) > max) max = std::fabs(xd[i]);
    return max;
  }
  /// The sum of (x_i w_i)² in index order: the norm CVODES's error test
  /// and Newton convergence test take (bit for bit the serial one).
  static double weighted_square_sum(N_Vector x, N_Vector w) noexcept {
    const double* xd = data(x);
    const double* wd = data(w);
    double sum = 0.0;
    for (int i = 0; i < N; ++i) {
      const double p = xd[i] * wd[i];
      sum += p * p;
    }
    return sum;
  }
  static double wrms_norm(N_Vector x, N_Vector w) noexcept {
    return std::sqrt(weighted_square_sum(x, w) / N);
  }
  static double min(N_Vector x) noexcept {
    const double* xd = data(x);
    double m = xd[0];
    for (int i = 1; i < N; ++i)
      if (xd[i] < m) m = xd[i];
    return m;
  }
  static void compare(double c, N_Vector x, N_Vector z) noexcept {
    const double* xd = data(x);
    double* zd = data(z);
    for (int i = 0; i < N; ++i) zd[i] = std::fabs(xd[i]) >= c ? 1.0 : 0.0;
  }

  static void install(N_Vector v) {
    N_Vector_Ops ops = v->ops;
    ops->nvlinearsum = linear_sum;
    ops->nvconst = constant;
    ops->nvprod = prod;
    ops->nvdiv = div;
    ops->nvscale = scale;
    ops->nvabs = abs;
    ops->nvinv = inv;
    ops->nvaddconst = add_const;
    ops->nvmaxnorm = max_norm;
    ops->nvwrmsnorm = wrms_norm;
    ops->nvmin = min;
    ops->nvcompare = compare;
    // The local reductions CVODES may call directly on serial vectors.
    ops->nvwsqrsumlocal = weighted_square_sum;
    ops->nvmaxnormlocal = max_norm;
    ops->nvminlocal = min;
  }
};

// ---------------------------------------------------------------------------
// Matrices: SUNDIALS 6's SUNMat*_Dense on a 27 × 27 matrix, whose data is
// one column-major array.

constexpr int kM = kFixedDenseSize;

bool fits(SUNMatrix A) noexcept {
  return SUNMatGetID(A) == SUNMATRIX_DENSE && SM_ROWS_D(A) == kM && SM_COLUMNS_D(A) == kM;
}

int matrix_zero(SUNMatrix A) noexcept {
  double* a = SM_DATA_D(A);
  for (int k = 0; k < kM * kM; ++k) a[k] = 0.0;
  return SUNMAT_SUCCESS;
}

int matrix_copy(SUNMatrix A, SUNMatrix B) noexcept {
  if (!fits(B)) return SUNMAT_ILL_INPUT;
  const double* a = SM_DATA_D(A);
  double* b = SM_DATA_D(B);
  for (int k = 0; k < kM * kM; ++k) b[k] = a[k];
  return SUNMAT_SUCCESS;
}

/// A <- c A + I: every entry scaled, then 1 added on the diagonal.
int matrix_scale_add_identity(double c, SUNMatrix A) noexcept {
  double* a = SM_DATA_D(A);
  for (int k = 0; k < kM * kM; ++k) a[k] *= c;
  for (int j = 0; j < kM; ++j) a[j * kM + j] += 1.0;
  return SUNMAT_SUCCESS;
}

SUNMatrix matrix_clone(SUNMatrix A) noexcept {
  SUNMatrix B = SUNDenseMatrix(kM, kM, A->sunctx);
  if (B) use_fixed_size_matrix_ops(B);
  return B;
}

}  // namespace

bool use_fixed_size_vector_ops(N_Vector v) {
  if (!v || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL) return false;
  switch (NV_LENGTH_S(v)) {
    case kLoopStates: VectorOps<kLoopStates>::install(v); return true;
    case kQuadratures: VectorOps<kQuadratures>::install(v); return true;
    default: return false;
  }
}

bool use_fixed_size_matrix_ops(SUNMatrix A) {
  if (!A || !fits(A)) return false;
  A->ops->zero = matrix_zero;
  A->ops->copy = matrix_copy;
  A->ops->scaleaddi = matrix_scale_add_identity;
  A->ops->clone = matrix_clone;
  return true;
}

}  // namespace formtune::detail
