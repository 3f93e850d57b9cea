#include "formtune/tuning/identification/savitzky_golay.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <stdexcept>
#include <string>

namespace formtune::identification {
namespace {
constexpr int kMaxCoefficients = 8;  // degree <= 7
}  // namespace

SmoothedSignal savitzky_golay(const std::vector<double>& t, const std::vector<double>& y,
                              const SavitzkyGolaySettings& options) {
  const int degree = options.degree;
  if (degree < 1)
    throw std::invalid_argument("savitzky_golay: degree must be >= 1, got " +
                                std::to_string(degree));
  if (!(options.half_window_s > 0.0))
    throw std::invalid_argument("savitzky_golay: half_window_s must be > 0");
  const std::size_t n = t.size();
  if (y.size() != n) throw std::invalid_argument("savitzky_golay: t and y differ in size");
  const std::size_t min_points = static_cast<std::size_t>(degree) + 2;
  if (n < static_cast<std::size_t>(degree) + 1)
    throw std::invalid_argument("savitzky_golay: need at least degree + 1 samples");

  if (degree + 1 > kMaxCoefficients)
    throw std::invalid_argument(
        "savitzky_golay: degree must be <= " + std::to_string(kMaxCoefficients - 1) + ", got " +
        std::to_string(degree));

  SmoothedSignal out;
  out.value.resize(n);
  out.derivative.resize(n);
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  using Small =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxCoefficients, kMaxCoefficients>;
  using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxCoefficients, 1>;
  Small normal;
  SmallVector rhs, c;
  Eigen::LDLT<Small> ldlt(degree + 1);
  std::size_t lo = 0, hi = 0;  // window [lo, hi)
  for (std::size_t k = 0; k < n; ++k) {
    while (t[k] - t[lo] > options.half_window_s) ++lo;
    if (hi < k + 1) hi = k + 1;
    while (hi < n && t[hi] - t[k] <= options.half_window_s) ++hi;
    std::size_t a = lo, e = hi;
    // Sparse data: widen towards the nearer neighbour until there are enough points.
    while (e - a < std::min(min_points, n)) {
      const bool can_left = a > 0, can_right = e < n;
      if (can_left && (!can_right || t[k] - t[a - 1] <= t[e] - t[k]))
        --a;
      else
        ++e;
    }
    const int m = static_cast<int>(e - a);
    // Scale time by the window so the Vandermonde matrix stays well conditioned.
    const double scale = std::max(t[e - 1] - t[k], t[k] - t[a]);
    A.resize(m, degree + 1);
    b.resize(m);
    for (int i = 0; i < m; ++i) {
      const double s = (t[a + i] - t[k]) / scale;
      double p = 1.0;
      for (int j = 0; j <= degree; ++j) {
        A(i, j) = p;
        p *= s;
      }
      b(i) = y[a + i];
    }
    // Normal equations of the (scaled, small) Vandermonde system; QR only if
    // they are not positive definite. Sized at most kMaxCoefficients so that
    // the per-sample fit allocates nothing (it runs for every sample of a log).
    normal.noalias() = A.transpose() * A;
    ldlt.compute(normal);
    if (ldlt.info() == Eigen::Success && ldlt.isPositive() &&
        ldlt.vectorD().minCoeff() > 1e-10 * ldlt.vectorD().maxCoeff()) {
      rhs.noalias() = A.transpose() * b;
      c = ldlt.solve(rhs);
    } else {
      c = A.colPivHouseholderQr().solve(b);
    }
    out.value[k] = c(0);
    out.derivative[k] = c(1) / scale;
  }
  return out;
}

SmoothedSignal savitzky_golay_at(const std::vector<double>& t, const std::vector<double>& y,
                                 const std::vector<double>& at,
                                 const SavitzkyGolaySettings& options) {
  const int degree = options.degree;
  if (degree < 1)
    throw std::invalid_argument("savitzky_golay: degree must be >= 1, got " +
                                std::to_string(degree));
  if (!(options.half_window_s > 0.0))
    throw std::invalid_argument("savitzky_golay: half_window_s must be > 0");
  const std::size_t n = t.size();
  if (y.size() != n) throw std::invalid_argument("savitzky_golay: t and y differ in size");
  if (n < static_cast<std::size_t>(degree) + 1)
    throw std::invalid_argument("savitzky_golay: need at least degree + 1 samples");
  const std::size_t min_points = std::min(static_cast<std::size_t>(degree) + 2, n);
  SmoothedSignal out;
  out.value.resize(at.size());
  out.derivative.resize(at.size());
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  for (std::size_t k = 0; k < at.size(); ++k) {
    const double c = at[k];
    std::size_t a = static_cast<std::size_t>(
        std::lower_bound(t.begin(), t.end(), c - options.half_window_s) - t.begin());
    std::size_t e = static_cast<std::size_t>(
        std::upper_bound(t.begin(), t.end(), c + options.half_window_s) - t.begin());
    if (e < a) e = a;
    while (e - a < min_points) {
      const bool can_left = a > 0, can_right = e < n;
      if (can_left && (!can_right || c - t[a - 1] <= t[e] - c))
        --a;
      else
        ++e;
    }
    const int m = static_cast<int>(e - a);
    const double scale = std::max({t[e - 1] - c, c - t[a], 1e-12});
    A.resize(m, degree + 1);
    b.resize(m);
    for (int i = 0; i < m; ++i) {
      const double s = (t[a + i] - c) / scale;
      double p = 1.0;
      for (int j = 0; j <= degree; ++j) {
        A(i, j) = p;
        p *= s;
      }
      b(i) = y[a + i];
    }
    const Eigen::VectorXd coef = A.colPivHouseholderQr().solve(b);
    out.value[k] = coef(0);
    out.derivative[k] = coef(1) / scale;
  }
  return out;
}

}  // namespace formtune::identification
