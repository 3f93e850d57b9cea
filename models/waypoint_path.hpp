// The centroid path through user waypoints (docs/model.md §3.7, "Waypoint
// paths"): rows (t_i, x_i, y_i[, theta_i]), i = 0..n-1, interpolated by
// quintic splines, with exact first to third derivatives for theta_d = atan2(x', y')
// and the controllers' qdot_d, qddot_d (reference.hpp's PathDerivatives).
//
// The spline. Each coordinate is a degree-5 B-spline s(t) = sum_j c_j N_j(t)
// on the knot vector (in seconds, not normalised)
//
//     k_0 = ... = k_5 = t_0,
//     k_{j+5} = (t_j + t_{j+1} + t_{j+2} + t_{j+3} + t_{j+4}) / 5,   j = 1..n-6,
//     k_n = ... = k_{n+5} = t_{n-1},
//
// de Boor's knot averaging (the formula of Eigen's SplineFitting::KnotAveraging,
// which fixes the ends at 0 and 1, so it is written out here). The n - 6
// interior knots are simple, so s is C4 (continuous through the 4th derivative; the
// 5th is piecewise constant). The n coefficients c_j solve the n interpolation
// conditions s(t_i) = v_i: no end derivative condition is imposed, the
// "not-a-knot" kind of end. For equally spaced t the interior knots are
// exactly t_3..t_{n-4}, i.e. the data sites t_1, t_2 and t_{n-3}, t_{n-2}
// are not knots. The spline space holds every polynomial of degree <= 5, so
// data sampled from such a polynomial is reproduced exactly (to rounding), and
// for smooth data the error is O(h^6) in the value and O(h^(6-k)) in the
// k-th derivative (h the largest spacing), largest in the first and last
// data intervals (measured on the lemniscate: 20 to 150 times the error 50 s
// away from the ends). The averaged knots satisfy the
// Schoenberg-Whitney conditions, so the system has a unique solution.
//
// The solve. The collocation matrix A_ij = N_j(t_i) has at most 6 non-zeros a
// row (the basis functions non-zero at t_i, from Eigen's Spline::BasisFunctions).
// It is stored as a band (the columns i - lower .. i + upper of row i, lower
// and upper read off the knot spans, 2 to 3 each) and eliminated in place
// without pivoting, de Boor's BANFAC/BANSLV: B-spline collocation matrices
// are totally positive, so the unpivoted band elimination is stable and
// creates no fill outside the band; x, y and theta are three right-hand
// sides of the one elimination. Time and memory are O(n). Kept by hand
// because Eigen has no banded solver and its SparseLU (tried first, natural
// ordering) costs 5 times the memory: for 10^6 rows of a circle SparseLU took
// 2.27 s and 691 MB peak, the band 0.58 s and 140 MB (the whole
// WaypointPath with its evaluation table: 1.3 s and 171 MB); for 10^7 rows
// (the loader's limit) the band takes 5.6 s and 1.4 GB, a quarter of it the
// input columns (WaypointPath: 12.6 s and 1.7 GB) (measured with a 20-line program timing
// WaypointPath(t, x, y) and reading getrusage's ru_maxrss, this machine). Eigen's
// SplineFitting::Interpolate is not used: it solves the same system densely (FullPivLU, O(n^3)).
//
// Evaluation. WaypointSpline evaluates with Eigen::Spline<double, Dim,
// 5>::derivatives<Order>(t): one binary search for the knot span
// (Spline::Span, std::upper_bound over the knots, O(log n)) and the non-zero
// basis derivatives by de Boor's recurrence (Piegl & Tiller A2.3), all
// fixed-size: about 200 ns a call. WaypointPath, which the closed loop
// evaluates at every right-hand side, converts the fitted spline once into its
// piecewise-polynomial form (tabulate(): Taylor coefficients of every piece
// at its left knot, from Eigen's derivatives<5> there) and evaluates by a
// binary search over the breaks and Horner's rule: the sampled control step
// with its reference costs 235 ns on a 10,000-row path against 182 ns on the
// circle's closed form, where Eigen's evaluation made it 406 ns
// (BM_ControlStepWithReference). The table costs 12 doubles a row (18 with
// theta) and doubles the fit's time. Eigen documents the parameter as u in
// [0, 1]; its code uses only differences of knots, so the knots are the
// times in seconds and the derivatives are d^k/dt^k directly.
//
// Outside [t_0, t_{n-1}] nothing is extrapolated: derivatives(t) and heading(t)
// evaluate at t clamped to the span (the value and derivatives at the nearest
// end). A run must lie within the span (the scenario reader refuses one
// that does not); the clamp only catches an integrator that evaluates a hair past the
// end (CVODE may step past t_final and interpolate back). No assertion, for
// the same reason.
//
// The theta column is taken as given and interpolated like x and y. A jump
// |theta_{i+1} - theta_i| > pi between consecutive rows is refused: it could
// be a wrap at ±pi or a fast turn, and the data cannot tell which. A column
// that never jumps by more than pi is continuous (unwrapped) as it stands, so
// no multiple of 2 pi is ever added.
//
// Errors are InputError with a one-line message; problem() returns the same
// message without throwing ("" when the input is accepted). Rows are counted
// from 0 in the messages.
#pragma once

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/Splines>

#include "formtune/models/errors.hpp"
#include "formtune/models/number_text.hpp"

namespace formtune {

/// Centroid path and its first three time derivatives (index 0..3).
struct PathDerivatives {
  double x[4];
  double y[4];
};

/// Below this speed [m/s] the path's tangent heading is not used
/// (docs/model.md §3.7, "Heading where the path stops").
inline constexpr double kStillSpeed_m_per_s = 1e-9;

/// The fewest waypoints a path may have: a single quintic needs 6 points.
inline constexpr std::size_t kMinWaypoints = 6;

namespace detail {

inline constexpr int kWaypointDegree = 5;

/// Interior knot k_{j+5}, j = 1..n-6 (knot averaging, see the top of this file).
inline double averaged_knot(const std::vector<double>& t, std::size_t j) {
  return (t[j] + t[j + 1] + t[j + 2] + t[j + 3] + t[j + 4]) / 5.0;
}

/// "" or why the times cannot carry the spline: fewer than 6, not finite, not
/// strictly increasing, or so close (relative to their magnitude) that two
/// averaged knots round to the same double.
inline std::string waypoint_times_problem(const std::vector<double>& t) {
  const std::size_t n = t.size();
  if (n < kMinWaypoints) return "a waypoint path needs at least 6 rows, got " + std::to_string(n);
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(t[i]))
      return "t at row " + std::to_string(i) + " is not finite (" + number_text(t[i]) + ")";
  for (std::size_t i = 1; i < n; ++i)
    if (!(t[i] > t[i - 1]))
      return "t must be strictly increasing, but row " + std::to_string(i) +
             " has t = " + number_text(t[i]) + " after " + number_text(t[i - 1]);
  double previous = t[0];
  for (std::size_t j = 1; j + kMinWaypoints <= n; ++j) {
    const double knot = averaged_knot(t, j);
    if (!(knot > previous))
      return "t values around row " + std::to_string(j + 2) +
             " are too close together (relative to their magnitude) to place the spline's knots";
    previous = knot;
  }
  if (!(t[n - 1] > previous))
    return "t values near the last row are too close together to place the spline's knots";
  return "";
}

/// "" or why a value column (already known to have the length of t) is refused.
inline std::string waypoint_column_problem(const char* name, const std::vector<double>& v) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      return std::string(name) + " at row " + std::to_string(i) + " is not finite (" +
             number_text(v[i]) + ")";
  return "";
}

/// The quintic interpolating spline of Dim columns over the times t (all
/// checked already: waypoint_times_problem(t) == "", each column of t's
/// length and finite). A null column is a zero row of the result.
template <int Dim>
Eigen::Spline<double, Dim, kWaypointDegree> fit_quintic(
    const std::vector<double>& t, const std::array<const std::vector<double>*, Dim>& columns) {
  using SplineType = Eigen::Spline<double, Dim, kWaypointDegree>;
  constexpr int p = kWaypointDegree;
  const Eigen::Index n = static_cast<Eigen::Index>(t.size());
  // Checked by the caller; repeated so the sizes below are visibly positive
  // (GCC's -Walloc-size-larger-than otherwise considers n < 0).
  if (n < static_cast<Eigen::Index>(kMinWaypoints)) throw InputError(waypoint_times_problem(t));

  typename SplineType::KnotVectorType knots(n + p + 1);
  for (int k = 0; k <= p; ++k) {
    knots(k) = t.front();
    knots(n + k) = t.back();
  }
  for (Eigen::Index j = 1; j + p < n; ++j)
    knots(j + p) = averaged_knot(t, static_cast<std::size_t>(j));

  // Row i holds N_{span_i-5..span_i}(t_i): its non-zeros are the 6 columns
  // from first_i = span_i - 5, and first_i does not decrease with i. The
  // band the elimination touches is [i - lower, i + upper] in row i.
  std::vector<Eigen::Index> first(t.size());
  Eigen::Index lower = 0, upper = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index f = SplineType::Span(t[static_cast<std::size_t>(i)], p, knots) - p;
    first[static_cast<std::size_t>(i)] = f;
    lower = std::max(lower, i - f);
    upper = std::max(upper, f + p - i);
  }
  const Eigen::Index width = lower + upper + 1;
  // band(i, k) holds A(i, i - lower + k), row-major so a row's band is contiguous.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> band =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Zero(n, width);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = t[static_cast<std::size_t>(i)];
    const Eigen::Index f = first[static_cast<std::size_t>(i)];
    const typename SplineType::BasisVectorType basis = SplineType::BasisFunctions(u, p, knots);
    for (int k = 0; k <= p; ++k) band(i, f + k - i + lower) = basis(k);
  }
  std::vector<Eigen::Index>().swap(first);

  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, Dim);
  for (int d = 0; d < Dim; ++d)
    if (columns[static_cast<std::size_t>(d)] != nullptr)
      rhs.col(d) =
          Eigen::Map<const Eigen::VectorXd>(columns[static_cast<std::size_t>(d)]->data(), n);
  // Gaussian elimination without pivoting, in the band (de Boor's BANFAC and
  // BANSLV, "A Practical Guide to Splines", ch. XII): the collocation matrix
  // is totally positive, so the unpivoted elimination is stable and no fill
  // leaves the band. A pivot that is not clearly non-zero means the
  // Schoenberg-Whitney conditions fail numerically (times far too close).
  for (Eigen::Index k = 0; k < n; ++k) {
    const double pivot = band(k, lower);
    if (!(std::abs(pivot) > 1e-12))
      throw InputError("the waypoint times give a singular interpolation system (row " +
                       std::to_string(k) + ")");
    const Eigen::Index last_row = std::min(n - 1, k + lower);
    for (Eigen::Index i = k + 1; i <= last_row; ++i) {
      const double factor = band(i, k - i + lower) / pivot;
      if (factor == 0.0) continue;
      band(i, k - i + lower) = 0.0;
      const Eigen::Index last_col = std::min(n - 1, k + upper);
      for (Eigen::Index j = k + 1; j <= last_col; ++j)
        band(i, j - i + lower) -= factor * band(k, j - k + lower);
      rhs.row(i) -= factor * rhs.row(k);
    }
  }
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    const Eigen::Index last_col = std::min(n - 1, k + upper);
    for (Eigen::Index j = k + 1; j <= last_col; ++j)
      rhs.row(k) -= band(k, j - k + lower) * rhs.row(j);
    rhs.row(k) /= band(k, lower);
  }
  band.resize(0, 0);
  const Eigen::MatrixXd& coefficients = rhs;
  if (!coefficients.allFinite())
    throw InputError("the waypoint times give an ill-conditioned interpolation system");
  const typename SplineType::ControlPointVectorType ctrls = coefficients.transpose().array();
  return SplineType(knots, ctrls);
}

}  // namespace detail

/// One coordinate v(t) through (t_i, v_i) as the quintic spline described at
/// the top of this file.
class WaypointSpline {
 public:
  using SplineType = Eigen::Spline<double, 1, detail::kWaypointDegree>;

  /// "" or the one-line reason the constructor would throw: fewer than 6
  /// rows, sizes differ, a value not finite, t not strictly increasing.
  static std::string problem(const std::vector<double>& t, const std::vector<double>& values) {
    if (t.size() != values.size())
      return "the t and value columns differ in length (" + std::to_string(t.size()) + " and " +
             std::to_string(values.size()) + ")";
    if (std::string p = detail::waypoint_times_problem(t); !p.empty()) return p;
    return detail::waypoint_column_problem("value", values);
  }

  /// Throws InputError with problem(t, values). O(n) time and memory.
  WaypointSpline(const std::vector<double>& t, const std::vector<double>& values)
      : spline_(checked_fit(t, values)) {}

  double t_begin_s() const { return spline_.knots()(0); }
  double t_end_s() const { return spline_.knots()(spline_.knots().size() - 1); }

  /// d[k] = d^k v / dt^k at t (clamped to [t_begin_s, t_end_s]), k = 0..Order.
  /// Order <= 5; the 5th derivative is piecewise constant (right limit at a knot).
  template <int Order = 3>
  std::array<double, Order + 1> derivatives(double t_s) const {
    static_assert(Order >= 0 && Order <= detail::kWaypointDegree);
    const auto d =
        spline_.template derivatives<Order>(std::min(std::max(t_s, t_begin_s()), t_end_s()));
    std::array<double, Order + 1> out;
    for (int k = 0; k <= Order; ++k) out[static_cast<std::size_t>(k)] = d(0, k);
    return out;
  }
  double value(double t_s) const { return derivatives<0>(t_s)[0]; }

  /// The knots k_0..k_{n+5} [s] and the underlying Eigen spline.
  const SplineType::KnotVectorType& knots() const { return spline_.knots(); }
  const SplineType& spline() const { return spline_; }

 private:
  static SplineType checked_fit(const std::vector<double>& t, const std::vector<double>& values) {
    if (const std::string p = problem(t, values); !p.empty()) throw InputError(p);
    return detail::fit_quintic<1>(t, {&values});
  }

  SplineType spline_;
};

/// theta_d and its first two time derivatives (index 0..2).
struct HeadingDerivatives {
  double theta[3];
};

/// The centroid path x(t), y(t) through waypoints, with an optional heading
/// theta(t), all on one knot vector (one factorisation, one span search per
/// evaluation).
class WaypointPath {
 public:
  /// Rows x, y, theta (theta zero when there is no theta column).
  using SplineType = Eigen::Spline<double, 3, detail::kWaypointDegree>;

  /// "" or the one-line reason the constructor would throw.
  static std::string problem(const std::vector<double>& t, const std::vector<double>& x,
                             const std::vector<double>& y) {
    if (t.size() != x.size() || t.size() != y.size())
      return "the t, x and y columns differ in length (" + std::to_string(t.size()) + ", " +
             std::to_string(x.size()) + " and " + std::to_string(y.size()) + ")";
    if (std::string p = detail::waypoint_times_problem(t); !p.empty()) return p;
    if (std::string p = detail::waypoint_column_problem("x", x); !p.empty()) return p;
    return detail::waypoint_column_problem("y", y);
  }
  /// With a theta column: also of t's length, finite, and never jumping by
  /// more than pi between consecutive rows (the top of this file says why).
  static std::string problem(const std::vector<double>& t, const std::vector<double>& x,
                             const std::vector<double>& y, const std::vector<double>& theta) {
    if (theta.size() != t.size())
      return "the theta column has " + std::to_string(theta.size()) + " rows, t has " +
             std::to_string(t.size());
    if (std::string p = problem(t, x, y); !p.empty()) return p;
    if (std::string p = detail::waypoint_column_problem("theta", theta); !p.empty()) return p;
    for (std::size_t i = 1; i < theta.size(); ++i)
      if (std::abs(theta[i] - theta[i - 1]) > std::numbers::pi)
        return "theta jumps by " + number_text(theta[i] - theta[i - 1]) + " rad between rows " +
               std::to_string(i - 1) + " and " + std::to_string(i) +
               ", more than pi: a wrap or a fast turn is ambiguous (unwrap the column or add rows)";
    return "";
  }

  /// Throw InputError with problem(...). O(n) time and memory.
  WaypointPath(const std::vector<double>& t, const std::vector<double>& x,
               const std::vector<double>& y)
      : spline_(checked_fit(t, x, y, nullptr)), has_theta_(false) {
    tabulate();
    hold_headings(t);
  }
  WaypointPath(const std::vector<double>& t, const std::vector<double>& x,
               const std::vector<double>& y, const std::vector<double>& theta)
      : spline_(checked_fit(t, x, y, &theta)), has_theta_(true) {
    tabulate();
    hold_headings(t);
  }

  bool has_theta() const { return has_theta_; }
  double t_begin_s() const { return spline_.knots()(0); }
  double t_end_s() const { return spline_.knots()(spline_.knots().size() - 1); }
  bool contains(double t_s) const { return t_s >= t_begin_s() && t_s <= t_end_s(); }

  /// x, y and their first three time derivatives at t, clamped to
  /// [t_begin_s, t_end_s]. O(log n), no allocation.
  PathDerivatives derivatives(double t_s) const {
    const double t = clamp(t_s);
    const std::size_t j = interval(t);
    const double dt = t - breaks_[j];
    PathDerivatives p;
    evaluate(&poly_[(j * dims_ + 0) * 6], dt, p.x);
    evaluate(&poly_[(j * dims_ + 1) * 6], dt, p.y);
    return p;
  }

  /// theta and its first two time derivatives at t, clamped likewise. Only
  /// with a theta column (has_theta()).
  HeadingDerivatives heading(double t_s) const {
    assert(has_theta_ && "WaypointPath::heading needs a theta column");
    const double t = clamp(t_s);
    const std::size_t j = interval(t);
    double d[4];
    evaluate(&poly_[(j * dims_ + 2) * 6], t - breaks_[j], d);
    return HeadingDerivatives{{d[0], d[1], d[2]}};
  }

  const SplineType& spline() const { return spline_; }

  /// The number of waypoints and their times [s].
  std::size_t size() const { return times_.size(); }
  const std::vector<double>& times() const { return times_; }

  /// True when the path moves (speed >= kStillSpeed_m_per_s) at some waypoint:
  /// a tangent heading is then defined at every time (held where it stops).
  bool moves() const { return moving_from_ < times_.size(); }

  /// The tangent heading held where the path is still at t (docs/model.md
  /// §3.7): atan2(x', y') at the latest waypoint t_i <= t at which the path
  /// moves, or at the first moving waypoint when none before t does. Only
  /// when moves(). O(log n), no allocation.
  double held_heading(double t_s) const {
    const auto after = std::upper_bound(times_.begin(), times_.end(), t_s);
    std::size_t i =
        after == times_.begin() ? 0 : static_cast<std::size_t>(after - times_.begin()) - 1;
    return held_[std::max(i, moving_from_)];
  }

  /// "" or why arc_length_times(x, y, speed) would throw.
  static std::string arc_length_problem(const std::vector<double>& x, const std::vector<double>& y,
                                        double speed_m_per_s, int refinements = 2) {
    if (x.size() != y.size())
      return "the x and y columns differ in length (" + std::to_string(x.size()) + " and " +
             std::to_string(y.size()) + ")";
    if (x.size() < kMinWaypoints)
      return "a waypoint path needs at least 6 rows, got " + std::to_string(x.size());
    if (!(std::isfinite(speed_m_per_s) && speed_m_per_s > 0.0))
      return "the speed of arc-length timing must be finite and > 0, got " +
             number_text(speed_m_per_s);
    if (refinements < 0 || refinements > 10)
      return "arc-length timing takes 0 to 10 refinements, got " + std::to_string(refinements);
    if (std::string p = detail::waypoint_column_problem("x", x); !p.empty()) return p;
    if (std::string p = detail::waypoint_column_problem("y", y); !p.empty()) return p;
    for (std::size_t i = 1; i < x.size(); ++i)
      if (x[i] == x[i - 1] && y[i] == y[i - 1])
        return "rows " + std::to_string(i - 1) + " and " + std::to_string(i) +
               " are the same point: arc-length timing needs distinct consecutive points";
    return "";
  }

  /// Times t_i = s_i / v (t_0 = 0) for points x, y run at the constant speed
  /// v [m/s]. s_i starts as the chord length (the cumulative distance between
  /// consecutive points). Each refinement fits the quintic spline (x(s), y(s))
  /// through the points at the current s_i and replaces s_i by that spline's
  /// own arc length: 5-point Gauss-Legendre of |(x', y')| on every [s_i, s_{i+1}].
  /// O(n) per refinement (one factorisation each). Throws InputError with
  /// arc_length_problem(...). docs/model.md §3.7 gives the measured speed ripple.
  static std::vector<double> arc_length_times(const std::vector<double>& x,
                                              const std::vector<double>& y, double speed_m_per_s,
                                              int refinements = 2) {
    if (const std::string p = arc_length_problem(x, y, speed_m_per_s, refinements); !p.empty())
      throw InputError(p);
    const std::size_t n = x.size();
    std::vector<double> s(n, 0.0);
    for (std::size_t i = 1; i < n; ++i)
      s[i] = s[i - 1] + std::hypot(x[i] - x[i - 1], y[i] - y[i - 1]);
    for (int r = 0; r < refinements; ++r) {
      if (const std::string p = detail::waypoint_times_problem(s); !p.empty())
        throw InputError("arc-length timing: " + p);
      const auto curve = detail::fit_quintic<2>(s, {&x, &y});
      // Gauss-Legendre, 5 nodes on [-1, 1]: exact for polynomials of degree 9.
      static constexpr double kNode[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                          0.5384693101056831, 0.9061798459386640};
      static constexpr double kWeight[5] = {0.2369268850561891, 0.4786286704993665,
                                            0.5688888888888889, 0.4786286704993665,
                                            0.2369268850561891};
      std::vector<double> next(n, 0.0);
      for (std::size_t i = 0; i + 1 < n; ++i) {
        const double mid = 0.5 * (s[i] + s[i + 1]), half = 0.5 * (s[i + 1] - s[i]);
        double length = 0.0;
        for (int q = 0; q < 5; ++q) {
          const auto d = curve.template derivatives<1>(mid + half * kNode[q]);
          length += kWeight[q] * std::hypot(d(0, 1), d(1, 1));
        }
        next[i + 1] = next[i] + half * length;
      }
      s.swap(next);
    }
    for (double& value : s) value /= speed_m_per_s;
    if (const std::string p = detail::waypoint_times_problem(s); !p.empty())
      throw InputError("arc-length timing: " + p);
    return s;
  }

 private:
  static SplineType checked_fit(const std::vector<double>& t, const std::vector<double>& x,
                                const std::vector<double>& y, const std::vector<double>* theta) {
    const std::string p = theta ? problem(t, x, y, *theta) : problem(t, x, y);
    if (!p.empty()) throw InputError(p);
    return detail::fit_quintic<3>(t, {&x, &y, theta});
  }
  double clamp(double t_s) const { return std::min(std::max(t_s, t_begin_s()), t_end_s()); }

  /// The polynomial piece of every knot interval, as Taylor coefficients at
  /// its left knot: poly_[(j dims_ + d) 6 + m] = s_d^(m)(breaks_[j]) / m!.
  /// Evaluating that (a binary search over the breaks, then Horner) is what
  /// derivatives() and heading() do (the top of this file says why).
  void tabulate() {
    const auto& knots = spline_.knots();
    const Eigen::Index p = detail::kWaypointDegree;
    breaks_.clear();
    for (Eigen::Index k = p; k + p < knots.size(); ++k)
      if (breaks_.empty() || knots(k) > breaks_.back()) breaks_.push_back(knots(k));
    dims_ = has_theta_ ? 3 : 2;
    const std::size_t dims = static_cast<std::size_t>(dims_);
    poly_.assign((breaks_.size() - 1) * dims * 6, 0.0);
    static constexpr double kFactorial[6] = {1, 1, 2, 6, 24, 120};
    for (std::size_t j = 0; j + 1 < breaks_.size(); ++j) {
      // At the left knot Eigen's span is the interval to its right (its
      // upper_bound), so these are the right-hand derivatives of piece j.
      const auto d = spline_.derivatives<detail::kWaypointDegree>(breaks_[j]);
      for (std::size_t dim = 0; dim < dims; ++dim)
        for (int m = 0; m <= p; ++m)
          poly_[(j * dims + dim) * 6 + static_cast<std::size_t>(m)] =
              d(static_cast<Eigen::Index>(dim), m) / kFactorial[m];
    }
  }

  /// The piece holding t (already clamped): the last break <= t, the last
  /// piece at t_end.
  std::size_t interval(double t) const {
    const auto after = std::upper_bound(breaks_.begin() + 1, breaks_.end() - 1, t);
    return static_cast<std::size_t>(after - breaks_.begin()) - 1;
  }

  /// d[k] = d^k/dt^k of the piece c at dt from its left knot, k = 0..3.
  static void evaluate(const double* c, double dt, double d[4]) {
    d[0] = ((((c[5] * dt + c[4]) * dt + c[3]) * dt + c[2]) * dt + c[1]) * dt + c[0];
    d[1] = (((5 * c[5] * dt + 4 * c[4]) * dt + 3 * c[3]) * dt + 2 * c[2]) * dt + c[1];
    d[2] = ((20 * c[5] * dt + 12 * c[4]) * dt + 6 * c[3]) * dt + 2 * c[2];
    d[3] = (60 * c[5] * dt + 24 * c[4]) * dt + 6 * c[3];
  }

  /// held_[i] = the tangent heading at the latest moving waypoint <= i
  /// (entries before the first moving waypoint are never read).
  void hold_headings(const std::vector<double>& t) {
    times_ = t;
    held_.assign(t.size(), 0.0);
    moving_from_ = t.size();
    double last = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const PathDerivatives p = derivatives(t[i]);
      if (std::hypot(p.x[1], p.y[1]) >= kStillSpeed_m_per_s) {
        last = std::atan2(p.x[1], p.y[1]);
        if (moving_from_ == t.size()) moving_from_ = i;
      }
      held_[i] = last;
    }
  }

  SplineType spline_;
  bool has_theta_;
  std::vector<double> breaks_;   ///< the distinct knots [s], tabulate()
  std::vector<double> poly_;     ///< the pieces' Taylor coefficients, tabulate()
  int dims_ = 2;                 ///< x, y (and theta)
  std::vector<double> times_;    ///< the waypoint times t_i [s]
  std::vector<double> held_;     ///< hold_headings()
  std::size_t moving_from_ = 0;  ///< the first moving waypoint (size() if none)
};

}  // namespace formtune
