// IAE and ITAE from signed integrals, step by step (docs/model.md §6;
// internal to formtune_simulation).
//
// Why: |q~_j| has a kink wherever q~_j crosses zero, and an integrator whose
// error test includes ∫|q~_j| dt shrinks its steps at every crossing
// (measured: 14–47 % of the continuous episodes' steps and half of the
// sampled *-smcv episodes' right-hand sides went to them; reports/benchmarks/
// README.md). So the integrator carries the smooth signed integrals
// E_j = ∫ q~_j dt and F_j = ∫ t q~_j dt under its error test instead, and
// after each accepted step [t0, t1] this adds
//   IAE_j  += Σ |E_j(s_{i+1}) - E_j(s_i)|,   ITAE_j += Σ |F_j(s_{i+1}) - F_j(s_i)|
// over the pieces of the step between the zeros s_i of q~_j. Within the step
// E_j is its cubic Hermite interpolant from E_j and q~_j at both ends (exact
// for a quadratic q~_j; error h^4 |q~_j'''| / 384), and the zeros are those
// of its derivative, a quadratic with the end values q~_j(t0), q~_j(t1) and
// the step's mean (E_j(t1) - E_j(t0)) / h, so up to two crossings per step
// are found, including two that leave the ends with the same sign. F_j at a
// zero is t E_j - t0 E_j(t0) - ∫ E_j (by parts) on the same interpolant, so
// IAE and ITAE are exact together (for a quadratic q~_j). A step without a
// zero adds |E_j(t1) - E_j(t0)| and |F_j(t1) - F_j(t0)|: exactly the
// integrator's own accuracy.
#pragma once

#include <array>
#include <cmath>

#include "formtune/models/formation.hpp"

namespace formtune::detail {

/// For the formation size D: 6 integrals for the triangle, 2N (sized at
/// construction) for the virtual structure.
template <int D = kTriangle>
class AbsoluteIntegralsT {
 public:
  using Vec = QVecT<double, D>;
  explicit AbsoluteIntegralsT(int size = D)
      : n_(D == kTriangle ? 6 : size),
        e0_(zero_vector<Vec>(size)),
        E0_(zero_vector<Vec>(size)),
        F0_(zero_vector<Vec>(size)),
        iae_(zero_vector<Vec>(size)),
        itae_(zero_vector<Vec>(size)) {}

  /// The start of a run: time, q~ and the signed integrals there.
  void start(double t, const double* q_error, const double* E, const double* F) {
    t0_ = t;
    for (int j = 0; j < count(); ++j) {
      e0_(j) = q_error[j];
      E0_(j) = E[j];
      F0_(j) = F[j];
    }
  }

  /// One accepted step to t1, with q~ and the signed integrals at t1 (a step
  /// of length 0 only restarts from there: a fresh start at t = 0 is one).
  void step(double t1, const double* q_error, const double* E, const double* F) {
    const double h = t1 - t0_;
    if (h > 0.0)
      for (int j = 0; j < count(); ++j) {
        std::array<double, 2> zeros{};
        const int n = crossings(h, e0_(j), q_error[j], E[j] - E0_(j), zeros);
        if (n == 0) {  // most steps: one sign throughout
          iae_(j) += std::abs(E[j] - E0_(j));
          itae_(j) += std::abs(F[j] - F0_(j));
          continue;
        }
        const Hermite E_step(h, e0_(j), q_error[j], E0_(j), E[j]);
        iae_(j) += pieces(E0_(j), E[j], zeros, n, [&](double z) { return E_step(z); });
        // F(t) - F(t0) = t E(t) - t0 E(t0) - ∫_t0^t E: exact wherever E_step is.
        itae_(j) += pieces(F0_(j), F[j], zeros, n, [&](double z) {
          return F0_(j) + (t0_ + h * z) * E_step(z) - t0_ * E0_(j) - E_step.integral(z);
        });
      }
    start(t1, q_error, E, F);
  }

  const Vec& iae() const { return iae_; }
  const Vec& itae() const { return itae_; }

  /// The zeros in (0, 1) of the quadratic g with g(0) = g0, g(1) = g1 whose
  /// integral over a step of length h is dG (mean dG / h), ascending; returns
  /// how many (0, 1 or 2).
  static int crossings(double h, double g0, double g1, double dG, std::array<double, 2>& zeros) {
    // h g(s) = a s^2 + b s + c (scaled by h: no division, same zeros).
    const double a = 3.0 * h * (g0 + g1) - 6.0 * dG, b = 6.0 * dG - h * (4.0 * g0 + 2.0 * g1),
                 c = h * g0;
    // The same nonzero sign at both ends (most steps): zeros only as a pair
    // around an interior extremum of the opposite sign. With sg = sign(g0),
    // sg g is convex there, its vertex -b / 2a inside (0, 1), and b^2 > 4 a c.
    if (g0 * g1 > 0.0) {
      const double sa = g0 > 0.0 ? a : -a, sb = g0 > 0.0 ? b : -b;
      if (!(sa > 0.0 && sb < 0.0 && sb > -2.0 * sa && b * b > 4.0 * a * c)) return 0;
    }
    int n = 0;
    auto keep = [&](double s) {
      if (s > 0.0 && s < 1.0) zeros[n++] = s;
    };
    const double scale = std::abs(a) + std::abs(b) + std::abs(c);
    if (!(scale > 0.0) || !std::isfinite(scale)) return 0;
    if (std::abs(a) <= 1e-12 * scale) {  // linear
      if (b != 0.0) keep(-c / b);
      return n;
    }
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) return 0;
    // The stable pair q / a and c / q (no cancellation).
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    keep(q / a);
    if (q != 0.0) keep(c / q);
    if (n == 2) {
      if (zeros[0] > zeros[1]) std::swap(zeros[0], zeros[1]);
      if (zeros[0] == zeros[1]) n = 1;  // a double zero: one boundary, no sign change
    }
    return n;
  }

  /// The cubic Hermite interpolant over a step of length h of G0, G1 with
  /// slopes g0, g1 (per unit time), at s in [0, 1]; its derivative is the
  /// quadratic of crossings() with the same end values and mean.
  struct Hermite {
    Hermite(double h, double g0, double g1, double G0, double G1)
        : h(h),
          g0(g0),
          G0(G0),
          a(3.0 * (g0 + g1) - 6.0 * (G1 - G0) / h),
          b(6.0 * (G1 - G0) / h - 4.0 * g0 - 2.0 * g1) {}
    double operator()(double s) const { return G0 + h * s * (g0 + s * (b / 2.0 + s * (a / 3.0))); }
    /// The integral over time of the interpolant from the step's start to s.
    double integral(double s) const {
      return h * s * (G0 + h * s * (g0 / 2.0 + s * (b / 6.0 + s * (a / 12.0))));
    }
    double h, g0, G0, a, b;
  };

  /// Σ |G(z_i+1) - G(z_i)| over [0, z_1, .., z_n, 1] with G(0) = G0 and
  /// G(1) = G1 (the integrator's values) and G(z_i) = at(z_i) in between.
  template <typename At>
  static double pieces(double G0, double G1, const std::array<double, 2>& zeros, int n, At&& at) {
    double sum = 0.0, previous = G0;
    for (int i = 0; i < n; ++i) {
      const double here = at(zeros[i]);
      sum += std::abs(here - previous);
      previous = here;
    }
    return sum + std::abs(G1 - previous);
  }

  /// The increment of ∫|g| over one step from the Hermite of G = ∫ g.
  static double absolute_increment(double h, double g0, double g1, double G0, double G1,
                                   const std::array<double, 2>& zeros, int n) {
    const Hermite G(h, g0, g1, G0, G1);
    return pieces(G0, G1, zeros, n, [&](double z) { return G(z); });
  }

 private:
  int count() const {
    if constexpr (D == kTriangle)
      return 6;
    else
      return n_;
  }

  double t0_ = 0.0;
  int n_;
  Vec e0_, E0_, F0_;
  Vec iae_, itae_;
};
using AbsoluteIntegrals = AbsoluteIntegralsT<kTriangle>;

}  // namespace formtune::detail
