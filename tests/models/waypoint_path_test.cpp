// Waypoint paths (docs/model.md §3, models/waypoint_path.hpp): the quintic
// interpolating spline passes through the points, its derivatives are the
// derivatives (central finite differences), it is C4 at the knots, it
// reproduces quintics, it converges like h^6 on the paper's circle and the
// lemniscate, bad input is refused by its message, and arc-length timing
// gives a near-constant speed.
//
// Not here: the proof that evaluation allocates nothing. tests/allocation_counter.hpp
// replaces the global operator new and goes in a binary of its own
// (tests/README.md); models_test is shared. (It would not see Eigen's heap
// either: Eigen allocates with std::malloc; EIGEN_RUNTIME_NO_MALLOC does.)
// EvaluationTypesAreFixedSize checks at compile time that Eigen's temporaries
// are fixed-size instead.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "formtune/models/reference.hpp"
#include "formtune/models/waypoint_path.hpp"

namespace formtune {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kPi = std::numbers::pi;

/// Uneven times from t0: gaps h (1 + 0.45 sin(1.7 i)), within [0.55 h, 1.45 h].
std::vector<double> uneven_times(std::size_t n, double t0, double h) {
  std::vector<double> t(n);
  t[0] = t0;
  for (std::size_t i = 1; i < n; ++i)
    t[i] = t[i - 1] + h * (1.0 + 0.45 * std::sin(1.7 * static_cast<double>(i)));
  return t;
}

/// Rough data of size O(1), the same on every platform (no RNG distribution).
std::vector<double> rough_values(std::size_t n, double phase) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(i);
    v[i] = std::sin(2.1 * x + phase) + 0.5 * std::cos(0.7 * x * x + phase);
  }
  return v;
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

double min_gap(const std::vector<double>& t) {
  double m = t[1] - t[0];
  for (std::size_t i = 2; i < t.size(); ++i) m = std::min(m, t[i] - t[i - 1]);
  return m;
}

/// S[k] = max |d^k s / dt^k| over 50 points per data interval, k = 0..5.
std::array<double, 6> derivative_scales(const WaypointSpline& s, std::size_t n) {
  std::array<double, 6> S{};
  const std::size_t m = 50 * (n - 1);
  for (std::size_t i = 0; i <= m; ++i) {
    const double tau = s.t_begin_s() + (s.t_end_s() - s.t_begin_s()) * static_cast<double>(i) /
                                           static_cast<double>(m);
    const auto d = s.derivatives<5>(tau);
    for (std::size_t k = 0; k < 6; ++k) S[k] = std::max(S[k], std::abs(d[k]));
  }
  return S;
}

/// max |c_j|: the coefficients that rounding errors scale with.
double max_coefficient(const WaypointSpline& s) { return s.spline().ctrls().abs().maxCoeff(); }

/// A bound on the rounding error of the k-th derivative of a spline whose
/// coefficients are at most C, with data no closer than h: the derivative of
/// a degree-q spline is a degree-(q-1) spline with coefficients
/// q (c_j - c_{j-1}) / (k_{j+q} - k_j), so each derivative multiplies the
/// coefficient bound by at most 2q / (knot distance) <= 10 / h (generously:
/// averaged knots are no closer than the data). The basis recurrence and the
/// products add a few dozen roundings: 100 eps times C (10/h)^k.
double rounding_bound(double C, double h, int k) {
  return 100.0 * kEps * C * std::pow(10.0 / h, k);
}

TEST(WaypointSplineTest, PassesThroughEveryPoint) {
  const std::vector<double> t = uneven_times(40, 100.0, 0.7);
  const std::vector<double> v = rough_values(40, 0.3);
  const WaypointSpline s(t, v);
  // The rows of the collocation matrix sum to 1 (partition of unity) and
  // SparseLU is backward stable, so the residual is a few eps · max|c_j|;
  // max|c_j| is within a small factor of max|v| (knot averaging keeps the
  // matrix well conditioned): 1e-12 relative leaves a margin of ~100.
  const double tol = 1e-12 * max_abs(v);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(s.value(t[i]), v[i], tol) << "row " << i;
  EXPECT_DOUBLE_EQ(s.t_begin_s(), t.front());
  EXPECT_DOUBLE_EQ(s.t_end_s(), t.back());
}

TEST(WaypointSplineTest, WorksWithTheMinimumOfSixRows) {
  const std::vector<double> t = {0.0, 0.5, 1.7, 2.0, 3.1, 4.0};
  const std::vector<double> v = {1.0, -2.0, 0.5, 0.25, 3.0, -1.0};
  const WaypointSpline s(t, v);
  EXPECT_EQ(s.knots().size(), 12);  // 6 + 6: one polynomial piece, no interior knot
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(s.value(t[i]), v[i], 1e-12 * 3.0);
}

TEST(WaypointSplineTest, DerivativesMatchCentralDifferences) {
  // Times far from 0: the knots are seconds, not Eigen's usual [0, 1], and a
  // missing chain-rule factor would show here.
  const std::vector<double> t = uneven_times(30, 1000.0, 0.8);
  const std::vector<double> v = rough_values(30, 1.1);
  const WaypointSpline s(t, v);
  const std::array<double, 6> S = derivative_scales(s, t.size());
  const double C = max_coefficient(s), hk = min_gap(t);
  // (d^{k-1}(tau + h) - d^{k-1}(tau - h)) / 2h - d^k(tau): Taylor gives at most
  // h²/6 · max|d^{k+2}| for k <= 3 (d^{k-1} is C2 with a bounded third
  // derivative, also across a knot); for k = 4, d^5 jumps at a knot, and the
  // bound is h/2 · max|d^5|. Rounding: the error of d^{k-1} at each end
  // (rounding_bound) plus the argument's own rounding (ulp(tau) · max|d^k|, a
  // shift of tau inside the basis recurrence), both divided by h.
  // h = 1e-3 of the smallest gap balances the two for k = 1..3.
  const double h = 1e-3 * hk;
  int checked = 0;
  for (double tau = t.front() + 0.013; tau < t.back() - 2 * h; tau += 0.0731) {
    const double tp = tau + h, tm = tau - h, step = tp - tm;  // the step actually taken
    const auto d = s.derivatives<5>(0.5 * (tp + tm));
    const auto p = s.derivatives<5>(tp);
    const auto m = s.derivatives<5>(tm);
    for (int k = 1; k <= 4; ++k) {
      const std::size_t ku = static_cast<std::size_t>(k);
      const double fd = (p[ku - 1] - m[ku - 1]) / step;
      const double truncation = k <= 3 ? h * h / 6.0 * S[ku + 2] : 0.5 * h * S[5];
      const double rounding =
          (2.0 * rounding_bound(C, hk, k - 1) + 4.0 * kEps * std::abs(tau) * S[ku]) / step;
      EXPECT_NEAR(d[ku], fd, 2.0 * (truncation + rounding)) << "k=" << k << " t=" << tau;
      // The test can fail: a derivative 0.1% off (1% for the 4th, whose
      // difference quotient is first order across a knot) is outside the tolerance.
      EXPECT_GT((k <= 3 ? 1e-3 : 1e-2) * S[ku], 2.0 * (truncation + rounding)) << "k=" << k;
    }
    ++checked;
  }
  EXPECT_GT(checked, 200);
}

TEST(WaypointSplineTest, IsC4AcrossInteriorKnots) {
  const std::vector<double> t = uneven_times(25, 0.0, 1.0);
  const std::vector<double> v = rough_values(25, 0.5);
  const WaypointSpline s(t, v);
  const std::array<double, 6> S = derivative_scales(s, t.size());
  const double C = max_coefficient(s);
  const auto& knots = s.knots();
  // Left and right limits at k ∓ delta: a continuous d^m moves by at most
  // 2 delta max|d^{m+1}| across [k - delta, k + delta] (plus rounding); a
  // jump of a C3-only spline would be of the order of max|d^4| itself.
  const double delta = 1e-9;  // s; knots are O(10) s, ulp 2e-15 s
  double max_jump5 = 0.0;
  int interior = 0;
  for (Eigen::Index j = 6; j + 6 < knots.size(); ++j) {
    const auto left = s.derivatives<5>(knots(j) - delta);
    const auto right = s.derivatives<5>(knots(j) + delta);
    for (std::size_t m = 0; m <= 4; ++m) {
      const double tol =
          2.0 * (2.0 * delta * S[m + 1] + 2.0 * rounding_bound(C, min_gap(t), static_cast<int>(m)));
      EXPECT_NEAR(left[m], right[m], tol) << "derivative " << m << " at knot " << j;
      EXPECT_LT(tol, 1e-6 * S[m]);  // a real jump would show
    }
    max_jump5 = std::max(max_jump5, std::abs(left[5] - right[5]));
    ++interior;
  }
  EXPECT_EQ(interior, static_cast<int>(t.size()) - 6);
  // The probe does see a jump where there is one: the 5th derivative,
  // piecewise constant, jumps at the knots.
  EXPECT_GT(max_jump5, 0.01 * S[5]);
}

/// p(t) = sum_k a_k (t - c)^k and its derivatives.
std::array<double, 6> polynomial(const std::vector<double>& a, double c, double t) {
  std::array<double, 6> d{};
  const double x = t - c;
  for (std::size_t k = 0; k < 6; ++k) {  // d^k/dt^k of x^j = j!/(j-k)! x^(j-k)
    for (std::size_t j = k; j < a.size(); ++j) {
      double f = 1.0;
      for (std::size_t q = j - k + 1; q <= j; ++q) f *= static_cast<double>(q);
      d[k] += a[j] * f * std::pow(x, static_cast<double>(j - k));
    }
  }
  return d;
}

double worst_polynomial_error(const std::vector<double>& a, std::size_t n, int k) {
  const std::vector<double> t = uneven_times(n, 0.0, 0.6);
  const double c = 0.5 * (t.front() + t.back());
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = polynomial(a, c, t[i])[0];
  const WaypointSpline s(t, v);
  double worst = 0.0;
  for (double tau = t.front(); tau <= t.back(); tau += 0.0377)
    worst = std::max(worst, std::abs(s.derivatives<5>(tau)[static_cast<std::size_t>(k)] -
                                     polynomial(a, c, tau)[static_cast<std::size_t>(k)]));
  return worst;
}

TEST(WaypointSplineTest, ReproducesQuinticPolynomials) {
  // The end conditions are of the not-a-knot kind (no derivative is imposed),
  // so every polynomial of degree <= 5 is in the spline space and is its own
  // interpolant: the error is rounding only, bounded by rounding_bound (the
  // coefficients are O(1) here, and the smallest knot distance is >= 0.33).
  const std::vector<double> a = {0.7, -1.3, 0.45, 0.21, -0.033, 0.0041};
  for (std::size_t n : {std::size_t{6}, std::size_t{9}, std::size_t{17}, std::size_t{40}}) {
    const std::vector<double> t = uneven_times(n, 0.0, 0.6);
    const double c = 0.5 * (t.front() + t.back());
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = polynomial(a, c, t[i])[0];
    const WaypointSpline s(t, v);
    const double C = max_coefficient(s), hk = 0.33;
    for (double tau = t.front(); tau <= t.back(); tau += 0.0377) {
      const auto d = s.derivatives<5>(tau);
      const auto e = polynomial(a, c, tau);
      for (std::size_t k = 0; k <= 5; ++k)
        EXPECT_NEAR(d[k], e[k], rounding_bound(C, hk, static_cast<int>(k)) + 1e-13 * std::abs(e[k]))
            << "n=" << n << " k=" << k << " t=" << tau;
    }
  }
  // And the test can fail: a degree-6 term is not reproduced.
  std::vector<double> a6 = a;
  a6.push_back(1e-3);
  EXPECT_GT(worst_polynomial_error(a6, 40, 0), 1e3 * rounding_bound(10.0, 0.33, 0));
}

/// Max errors of x, y and their derivatives 1..3 against the analytic path.
struct PathError {
  double h;
  double err[4];
};

PathError path_error(const ReferenceSpec& ref, double t0, double duration, double h) {
  const std::size_t n = static_cast<std::size_t>(std::lround(duration / h)) + 1;
  std::vector<double> t(n), x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = t0 + h * static_cast<double>(i);
    const PathDerivatives p = centroid_path(ref, t[i]);
    x[i] = p.x[0];
    y[i] = p.y[0];
  }
  const WaypointPath path(t, x, y);
  PathError e{h, {0.0, 0.0, 0.0, 0.0}};
  const std::size_t m = 16 * (n - 1);  // 16 points a data interval, both ends included
  for (std::size_t i = 0; i <= m; ++i) {
    const double tau = t0 + duration * static_cast<double>(i) / static_cast<double>(m);
    const PathDerivatives s = path.derivatives(tau), p = centroid_path(ref, tau);
    for (int k = 0; k < 4; ++k)
      e.err[k] = std::max({e.err[k], std::abs(s.x[k] - p.x[k]), std::abs(s.y[k] - p.y[k])});
  }
  return e;
}

/// Prints the table (docs/model.md §3 quotes it) and returns its rows.
std::vector<PathError> error_table(const char* name, const ReferenceSpec& ref, double t0,
                                   double duration, const std::vector<double>& spacings) {
  std::vector<PathError> rows;
  std::printf("%s, %g..%g s: max |error| of x and y and of their derivatives\n", name, t0,
              t0 + duration);
  std::printf("| h [s] | position [m] | 1st [m/s] | 2nd [m/s²] | 3rd [m/s³] | observed orders |\n");
  for (double h : spacings) {
    rows.push_back(path_error(ref, t0, duration, h));
    const PathError& r = rows.back();
    std::printf("| %g | %.2e | %.2e | %.2e | %.2e |", h, r.err[0], r.err[1], r.err[2], r.err[3]);
    if (rows.size() > 1) {
      const PathError& q = rows[rows.size() - 2];
      for (int k = 0; k < 4; ++k)
        std::printf(" %.2f", std::log(q.err[k] / r.err[k]) / std::log(q.h / r.h));
    }
    std::printf(" |\n");
  }
  return rows;
}

/// Rounding floor of the k-th derivative of values of size 10 m sampled
/// every h: eps · 10 / h^k. A pair of rows measures an order only while the
/// finer error stays 100 times above it.
double rounding_floor(int k, double h) { return kEps * 10.0 * std::pow(1.0 / h, k); }

/// The observed order log(e1/e2) / log(h1/h2) of derivative k lies in
/// [lo, hi] for every pair of rows whose coarser spacing is <= max_h (past
/// the pre-asymptotic rows) and whose finer error is above the floor.
void expect_order(const std::vector<PathError>& rows, int k, double max_h, double lo, double hi) {
  int pairs = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i - 1].h > max_h || rows[i].err[k] < 100.0 * rounding_floor(k, rows[i].h)) continue;
    const double order =
        std::log(rows[i - 1].err[k] / rows[i].err[k]) / std::log(rows[i - 1].h / rows[i].h);
    EXPECT_GT(order, lo) << "derivative " << k << ", h " << rows[i - 1].h << " -> " << rows[i].h;
    EXPECT_LT(order, hi) << "derivative " << k << ", h " << rows[i - 1].h << " -> " << rows[i].h;
    ++pairs;
  }
  EXPECT_GE(pairs, 2) << "derivative " << k << ": too few spacings above the rounding floor";
}

TEST(WaypointPathTest, PaperCircleConvergesLikeHToTheSixth) {
  const ReferenceSpec circle;  // the paper's: center (1, 1), R = 10, 0.01 rad/s
  const std::vector<PathError> rows =
      error_table("circle", circle, 0.0, 50.0, {10.0, 5.0, 2.5, 1.25, 0.625});
  // O(h^(6-k)) for the k-th derivative. h = 10 s (6 rows: one quintic) is
  // pre-asymptotic (measured 6.75 5.69 4.62 3.51); from 5 s on the orders
  // agree with 6 - k to 0.1 until the rounding floor.
  for (int k = 0; k < 4; ++k) expect_order(rows, k, 5.0, 6 - k - 0.3, 6 - k + 0.3);
}

TEST(WaypointPathTest, PaperCircleSampledEverySecondIsReproduced) {
  const ReferenceSpec circle;
  const PathError e = path_error(circle, 0.0, 50.0, 1.0);
  std::printf("circle every 1 s: %.2e m, %.2e m/s, %.2e m/s², %.2e m/s³\n", e.err[0], e.err[1],
              e.err[2], e.err[3]);
  // The truncation error at 1 s, from the 1.25 s row of the table above
  // scaled by (1/1.25)^(6-k): 1.4e-13 m, 1.0e-12 m/s, 4.9e-12 m/s², 1.3e-11
  // m/s³ (measured: within 5 % of that). Twice that is asserted (position:
  // 1e-12, the rounding floor of values of 10 m being ~1e-14). Relative to the
  // circle's own R w^k (0.1 m/s, 1e-3 m/s², 1e-5 m/s³): 2e-11, 1e-8, 3e-6.
  EXPECT_LT(e.err[0], 1e-12);
  EXPECT_LT(e.err[1], 2e-12);
  EXPECT_LT(e.err[2], 1e-11);
  EXPECT_LT(e.err[3], 3e-11);
}

TEST(WaypointPathTest, LemniscateConvergesAndIsReproducedAtHalfASecond) {
  ReferenceSpec lemniscate;
  lemniscate.type = PathType::kLemniscate;  // x = 1 + 10 sin(0.01 t), y = 1 + 5 sin(0.02 t)
  // One period from t = 0, as a run starts. The error peaks in the first data
  // interval (the not-a-knot ends), where both coordinates' 6th derivatives
  // (~ sin(w t), sin(2 w t)) vanish at t = 0, so the observed order there is
  // 7 - k, one more than the interior's 6 - k. Asserted: at least 6 - k.
  const std::vector<PathError> rows =
      error_table("lemniscate", lemniscate, 0.0, 630.0, {10.0, 5.0, 2.5, 1.25, 0.5});
  for (int k = 0; k < 4; ++k) expect_order(rows, k, 5.0, 6 - k - 0.3, 7 - k + 0.3);
  // Sampled every 0.5 s over the period (1261 rows): the truncation error is
  // below the rounding floor in position and near it in the derivatives
  // (measured 9.6e-15 m, 2.0e-14 m/s, 1.4e-13 m/s², 7.6e-13 m/s³). Asserted:
  // 1e-12 for position and the 1st, 2nd derivatives (the floor ~1e-14 / h^k
  // times the conditioning of the derivatives), 1e-11 for the 3rd.
  const PathError& e = rows.back();
  EXPECT_LT(e.err[0], 1e-12);
  EXPECT_LT(e.err[1], 1e-12);
  EXPECT_LT(e.err[2], 1e-12);
  EXPECT_LT(e.err[3], 1e-11);
}

TEST(WaypointPathTest, LemniscateAwayFromTheZerosConvergesLikeHToTheSixth) {
  ReferenceSpec lemniscate;
  lemniscate.type = PathType::kLemniscate;
  // The same period from t = 37 s, where no 6th derivative vanishes at an end:
  // the order is 6 - k, as on the circle.
  const std::vector<PathError> rows =
      error_table("lemniscate", lemniscate, 37.0, 630.0, {10.0, 5.0, 2.5, 1.25, 0.5});
  for (int k = 0; k < 4; ++k) expect_order(rows, k, 5.0, 6 - k - 0.3, 6 - k + 0.3);
}

TEST(WaypointPathTest, MatchesItsCoordinateSplines) {
  const std::vector<double> t = uneven_times(30, 5.0, 0.9);
  const std::vector<double> x = rough_values(30, 0.1), y = rough_values(30, 2.0);
  std::vector<double> theta(30);
  for (std::size_t i = 0; i < theta.size(); ++i)
    theta[i] = 3.0 - 0.2 * t[i];  // crosses -pi: continuous, accepted
  const WaypointPath path(t, x, y, theta);
  const WaypointSpline sx(t, x), sy(t, y), st(t, theta);
  EXPECT_TRUE(path.has_theta());
  for (double tau = t.front(); tau <= t.back(); tau += 0.173) {
    const PathDerivatives p = path.derivatives(tau);
    const HeadingDerivatives th = path.heading(tau);
    const auto dx = sx.derivatives<3>(tau), dy = sy.derivatives<3>(tau);
    const auto dt = st.derivatives<2>(tau);
    // The same factorisation solves the three columns; only the solve's
    // rounding differs (a few eps times the coefficients, per derivative order).
    for (std::size_t k = 0; k < 4; ++k) {
      const int ki = static_cast<int>(k);
      EXPECT_NEAR(p.x[k], dx[k], rounding_bound(max_coefficient(sx), min_gap(t), ki)) << k;
      EXPECT_NEAR(p.y[k], dy[k], rounding_bound(max_coefficient(sy), min_gap(t), ki)) << k;
      if (k < 3) {
        EXPECT_NEAR(th.theta[k], dt[k], rounding_bound(max_coefficient(st), min_gap(t), ki)) << k;
      }
    }
  }
  // theta is linear: reproduced with its exact derivatives, through -pi.
  const HeadingDerivatives mid = path.heading(20.0);
  EXPECT_NEAR(mid.theta[0], 3.0 - 0.2 * 20.0, 1e-12);
  EXPECT_NEAR(mid.theta[1], -0.2, 1e-11);
  EXPECT_NEAR(mid.theta[2], 0.0, 1e-10);
}

TEST(WaypointPathTest, ClampsOutsideItsSpan) {
  const std::vector<double> t = uneven_times(12, 2.0, 1.0);
  const WaypointPath path(t, rough_values(12, 0.2), rough_values(12, 0.9));
  EXPECT_TRUE(path.contains(t.front()));
  EXPECT_TRUE(path.contains(t.back()));
  EXPECT_FALSE(path.contains(t.front() - 1e-9));
  EXPECT_FALSE(path.contains(t.back() + 1e-9));
  EXPECT_FALSE(path.has_theta());
  const PathDerivatives end = path.derivatives(t.back()), after = path.derivatives(t.back() + 7.0);
  const PathDerivatives begin = path.derivatives(t.front()),
                        before = path.derivatives(t.front() - 7.0);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(after.x[k], end.x[k]) << k;
    EXPECT_EQ(after.y[k], end.y[k]) << k;
    EXPECT_EQ(before.x[k], begin.x[k]) << k;
    EXPECT_EQ(before.y[k], begin.y[k]) << k;
  }
}

TEST(WaypointPathTest, EvaluationTypesAreFixedSize) {
  // What Eigen's evaluation returns and uses inside (Spline.h) has a
  // compile-time maximum size, so it lives on the stack.
  using Path = WaypointPath::SplineType;
  using PathDerivativeArray = decltype(std::declval<const Path&>().derivatives<3>(0.0));
  static_assert(PathDerivativeArray::MaxSizeAtCompileTime == 3 * 4);
  using PathBasis = Eigen::SplineTraits<Path>::BasisDerivativeType;
  static_assert(PathBasis::MaxSizeAtCompileTime == 6 * 6);
  using One = WaypointSpline::SplineType;
  using OneDerivativeArray = decltype(std::declval<const One&>().derivatives<5>(0.0));
  static_assert(OneDerivativeArray::MaxSizeAtCompileTime == 6);
  static_assert(Eigen::SplineTraits<One>::BasisVectorType::SizeAtCompileTime == 6);
  SUCCEED();
}

TEST(WaypointPathTest, TenThousandPointsAreFittedInLinearTime) {
  // A random walk with uneven times; a dense solve (SplineFitting::Interpolate)
  // would need 800 MB and minutes here. No timing assertion: it completes.
  const std::size_t n = 10000;
  const std::vector<double> t = uneven_times(n, 0.0, 0.1);
  std::vector<double> x(n), y(n);
  const std::vector<double> dx = rough_values(n, 0.0), dy = rough_values(n, 1.0);
  for (std::size_t i = 1; i < n; ++i) {
    x[i] = x[i - 1] + 0.1 * dx[i];
    y[i] = y[i - 1] + 0.1 * dy[i];
  }
  const WaypointPath path(t, x, y);
  const double scale = std::max(max_abs(x), max_abs(y));
  double worst = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const PathDerivatives p = path.derivatives(t[i]);
    worst = std::max({worst, std::abs(p.x[0] - x[i]), std::abs(p.y[0] - y[i])});
  }
  EXPECT_LT(worst, 1e-12 * scale);  // the same residual argument as PassesThroughEveryPoint
  EXPECT_EQ(path.spline().knots().size(), static_cast<Eigen::Index>(n + 6));
}

// ---- bad input, each by its message ----

TEST(WaypointPathTest, RefusesBadInputByItsMessage) {
  const std::vector<double> t = {0, 1, 2, 3, 4, 5, 6};
  const std::vector<double> x = {0, 1, 2, 3, 4, 5, 6}, y = {1, 1, 1, 1, 1, 1, 1};
  EXPECT_EQ(WaypointPath::problem(t, x, y), "");
  EXPECT_EQ(WaypointPath::problem(t, x, y, {0, 0.5, 1, 1.5, 2, 2.5, 3}), "");

  const std::vector<double> five = {0, 1, 2, 3, 4};
  EXPECT_EQ(WaypointPath::problem(five, five, five),
            "a waypoint path needs at least 6 rows, got 5");
  EXPECT_THAT([&] { (void)WaypointPath(five, five, five); },
              ThrowsMessage<InputError>(HasSubstr("at least 6 rows, got 5")));
  EXPECT_THAT([&] { (void)WaypointSpline(five, five); },
              ThrowsMessage<InputError>(HasSubstr("at least 6 rows, got 5")));

  EXPECT_EQ(WaypointPath::problem(t, x, five),
            "the t, x and y columns differ in length (7, 7 and 5)");
  EXPECT_EQ(WaypointSpline::problem(t, five), "the t and value columns differ in length (7 and 5)");
  EXPECT_EQ(WaypointPath::problem(t, x, y, five), "the theta column has 5 rows, t has 7");

  std::vector<double> bad = t;
  bad[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(WaypointPath::problem(bad, x, y), "t at row 3 is not finite (nan)");
  EXPECT_EQ(WaypointPath::problem(t, bad, y), "x at row 3 is not finite (nan)");
  EXPECT_EQ(WaypointPath::problem(t, x, bad), "y at row 3 is not finite (nan)");
  bad[3] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(WaypointPath::problem(t, x, y, bad), "theta at row 3 is not finite (inf)");
  EXPECT_EQ(WaypointSpline::problem(t, bad), "value at row 3 is not finite (inf)");

  std::vector<double> same = t;
  same[4] = 3;
  EXPECT_EQ(WaypointPath::problem(same, x, y),
            "t must be strictly increasing, but row 4 has t = 3 after 3");
  std::vector<double> back = t;
  back[5] = 3.5;
  EXPECT_EQ(WaypointPath::problem(back, x, y),
            "t must be strictly increasing, but row 5 has t = 3.5 after 4");
  EXPECT_THAT([&] { (void)WaypointPath(back, x, y); },
              ThrowsMessage<InputError>(HasSubstr("strictly increasing")));

  // Strictly increasing, but one ulp apart at 1e6 s: five of them average
  // onto the same double, so two knots would coincide.
  std::vector<double> crowded(20, 1e6);
  for (std::size_t i = 1; i < crowded.size(); ++i) crowded[i] = std::nextafter(crowded[i - 1], 2e6);
  const std::vector<double> zeros(crowded.size(), 0.0);
  EXPECT_THAT(WaypointPath::problem(crowded, zeros, zeros), HasSubstr("too close together"));

  // theta: a jump of more than pi is refused, up to pi is taken as given.
  std::vector<double> wrapped = {3.0, 3.1, -3.1, -3.0, -2.9, -2.8, -2.7};
  EXPECT_EQ(WaypointPath::problem(t, x, y, wrapped),
            "theta jumps by -6.2 rad between rows 1 and 2, more than pi: a wrap or a fast turn is "
            "ambiguous (unwrap the column or add rows)");
  EXPECT_THAT([&] { (void)WaypointPath(t, x, y, wrapped); },
              ThrowsMessage<InputError>(HasSubstr("theta jumps by -6.2 rad")));
  std::vector<double> fast = {-kPi, 0.0, kPi, 0.0, -kPi, 0.0, kPi};  // every jump exactly pi
  EXPECT_EQ(WaypointPath::problem(t, x, y, fast), "");
  fast.back() = std::nextafter(kPi, 4.0);
  EXPECT_THAT(WaypointPath::problem(t, x, y, fast),
              HasSubstr("between rows 5 and 6, more than pi"));
}

TEST(WaypointPathTest, RefusesBadArcLengthInputByItsMessage) {
  const std::vector<double> x = {0, 1, 2, 3, 4, 5}, y = {0, 0, 1, 1, 2, 2};
  EXPECT_EQ(WaypointPath::arc_length_problem(x, y, 0.5), "");
  EXPECT_EQ(WaypointPath::arc_length_problem(x, {0, 1}, 0.5),
            "the x and y columns differ in length (6 and 2)");
  EXPECT_EQ(WaypointPath::arc_length_problem({0, 1}, {0, 1}, 0.5),
            "a waypoint path needs at least 6 rows, got 2");
  EXPECT_EQ(WaypointPath::arc_length_problem(x, y, 0.0),
            "the speed of arc-length timing must be finite and > 0, got 0");
  EXPECT_EQ(WaypointPath::arc_length_problem(x, y, -1.0),
            "the speed of arc-length timing must be finite and > 0, got -1");
  EXPECT_EQ(WaypointPath::arc_length_problem(x, y, 1.0, -1),
            "arc-length timing takes 0 to 10 refinements, got -1");
  EXPECT_EQ(WaypointPath::arc_length_problem({0, 1, 2, 2, 4, 5}, {0, 0, 1, 1, 2, 2}, 1.0),
            "rows 2 and 3 are the same point: arc-length timing needs distinct consecutive points");
  EXPECT_THAT([&] { (void)WaypointPath::arc_length_times(x, y, std::nan("")); },
              ThrowsMessage<InputError>(HasSubstr("finite and > 0, got nan")));
}

// ---- arc-length timing ----

/// max |(|(x', y')| - v)| / v over 32 points a data interval.
double speed_ripple(const WaypointPath& path, double v, std::size_t n) {
  double worst = 0.0;
  const std::size_t m = 32 * (n - 1);
  for (std::size_t i = 0; i <= m; ++i) {
    const double tau = path.t_begin_s() + (path.t_end_s() - path.t_begin_s()) *
                                              static_cast<double>(i) / static_cast<double>(m);
    const PathDerivatives p = path.derivatives(tau);
    worst = std::max(worst, std::abs(std::hypot(p.x[1], p.y[1]) - v) / v);
  }
  return worst;
}

TEST(WaypointPathTest, ArcLengthTimingGivesANearConstantSpeed) {
  // The paper's circle (R = 10 m), about 300° of it sampled at 60 uneven
  // angles (gaps 5° · (1 ± 0.45)), run at v = 0.1 m/s (the paper's speed R w).
  const double R = 10.0, v = 0.1;
  std::vector<double> phi = uneven_times(60, 0.0, 5.0 * kPi / 180.0);
  const std::size_t n = phi.size();
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = 1.0 + R * std::cos(phi[i]);
    y[i] = 1.0 + R * std::sin(phi[i]);
  }
  const double arc = R * phi.back();
  std::printf("arc-length timing, circle R = 10 m, %zu uneven points over %.3f rad, v = 0.1 m/s\n",
              n, phi.back());
  std::printf("| refinements | max |speed - v| / v | |t_end v - arc| / arc |\n");
  std::array<double, 4> ripple{}, length_error{};
  for (int r = 0; r <= 3; ++r) {
    const std::vector<double> t = WaypointPath::arc_length_times(x, y, v, r);
    EXPECT_EQ(t.front(), 0.0);
    const WaypointPath path(t, x, y);
    ripple[static_cast<std::size_t>(r)] = speed_ripple(path, v, n);
    length_error[static_cast<std::size_t>(r)] = std::abs(t.back() * v - arc) / arc;
    std::printf("| %d | %.2e | %.2e |\n", r, ripple[static_cast<std::size_t>(r)],
                length_error[static_cast<std::size_t>(r)]);
  }
  // Chord length alone: chords are short of the arc by (gap)²/24 relative, up
  // to (7.25°)²/24 = 6.7e-4, and uneven gaps make that a speed ripple.
  EXPECT_GT(ripple[0], 1e-4);
  // Refined on the spline's own arc length: the ripple left is the spline's
  // deviation from an arc-length parametrisation between the points, O(h^5)
  // (measured 6.4e-6 after one refinement, 1.6e-7 after two, 1.4e-7 after
  // three); the total length then agrees with R phi to 1e-10.
  EXPECT_LT(ripple[2], 1e-6);
  EXPECT_LT(ripple[2], 1e-3 * ripple[0]);
  EXPECT_LT(length_error[2], 1e-9);
}

}  // namespace
}  // namespace formtune
