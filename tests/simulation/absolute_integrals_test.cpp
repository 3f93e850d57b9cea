// IAE and ITAE from signed integrals (absolute_integrals.hpp) against closed
// forms: exact where q~ is quadratic in time within every step (the Hermite
// model is then exact), to the interpolation order for a sine, for steps with
// no, one and two zeros.
#include "formtune/simulation/detail/absolute_integrals.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <numbers>

namespace formtune::detail {
namespace {

// Feeds q~_0(t) = e(t) (other components 0) with its exact signed integrals
// at the step ends t_0 .. t_n, as an integrator that hits them exactly would.
AbsoluteIntegrals run(const std::function<double(double)>& e,
                      const std::function<double(double)>& E,  // ∫_0^t e
                      const std::function<double(double)>& F,  // ∫_0^t s e(s) ds
                      double t_end, int steps) {
  AbsoluteIntegrals a;
  auto feed = [&](double t, bool first) {
    const double q[6] = {e(t), 0, 0, 0, 0, 0}, Ev[6] = {E(t), 0, 0, 0, 0, 0},
                 Fv[6] = {F(t), 0, 0, 0, 0, 0};
    if (first)
      a.start(t, q, Ev, Fv);
    else
      a.step(t, q, Ev, Fv);
  };
  feed(0.0, true);
  for (int k = 1; k <= steps; ++k) feed(t_end * k / steps, false);
  return a;
}

TEST(AbsoluteIntegrals, ExactForAQuadraticWithTwoZerosInsideOneStep) {
  // e = (t - 0.3)(t - 0.7) on [0, 1] in one step: both zeros inside, the ends
  // of the same sign, so |∫e| alone would be wrong.
  auto e = [](double t) { return (t - 0.3) * (t - 0.7); };
  auto E = [](double t) { return t * t * t / 3.0 - 0.5 * t * t + 0.21 * t; };
  auto F = [](double t) { return t * t * t * t / 4.0 - t * t * t / 3.0 + 0.105 * t * t; };
  // ∫_0^1 |e| = E(0.3) - (E(0.7) - E(0.3)) + (E(1) - E(0.7)).
  const double iae = E(0.3) - (E(0.7) - E(0.3)) + (E(1.0) - E(0.7));
  const AbsoluteIntegrals a = run(e, E, F, 1.0, 1);
  EXPECT_NEAR(a.iae()(0), iae, 1e-15);
  EXPECT_GT(a.iae()(0), std::abs(E(1.0)) + 0.01);  // the two zeros matter
  // ITAE at the zeros by parts on the same (exact) interpolant of E: exact too.
  const double itae = F(0.3) - (F(0.7) - F(0.3)) + (F(1.0) - F(0.7));
  EXPECT_NEAR(a.itae()(0), itae, 1e-15);
  EXPECT_EQ(a.iae()(1), 0.0);
}

TEST(AbsoluteIntegrals, StepsWithoutAZeroAddTheSignedIncrement) {
  auto e = [](double t) { return -(1.0 + t); };
  auto E = [](double t) { return -(t + 0.5 * t * t); };
  auto F = [](double t) { return -(0.5 * t * t + t * t * t / 3.0); };
  const AbsoluteIntegrals a = run(e, E, F, 2.0, 7);
  EXPECT_DOUBLE_EQ(a.iae()(0), 4.0);               // ∫_0^2 (1 + t) dt
  EXPECT_DOUBLE_EQ(a.itae()(0), 2.0 + 8.0 / 3.0);  // ∫_0^2 t (1 + t) dt
}

TEST(AbsoluteIntegrals, ConvergesAtTheInterpolationOrderForASine) {
  // e = sin(3 t) on [0, 4]: zeros at 3 t = pi, 2 pi, 3 pi, none on a step
  // end; the exact IAE and ITAE are summed over the pieces between them.
  const double w = 3.0, T = 4.0;
  auto e = [&](double t) { return std::sin(w * t); };
  auto E = [&](double t) { return (1.0 - std::cos(w * t)) / w; };
  auto F = [&](double t) { return (std::sin(w * t) - w * t * std::cos(w * t)) / (w * w); };
  double iae = 0.0, itae = 0.0, previous = 0.0;
  for (int k = 1; k <= 4; ++k) {
    const double t = std::min(k * std::numbers::pi / w, T);
    iae += std::abs(E(t) - E(previous));
    itae += std::abs(F(t) - F(previous));
    previous = t;
    if (t == T) break;
  }
  double previous_error = 0.0;
  for (int steps : {37, 74, 148}) {  // no step end at a zero
    const AbsoluteIntegrals a = run(e, E, F, T, steps);
    const double error = std::abs(a.iae()(0) - iae) + std::abs(a.itae()(0) - itae);
    EXPECT_LT(error, 1e-3 * std::pow(37.0 / steps, 4)) << steps;
    // Halving h divides the error by about 2^4 (the crossing steps' E error is
    // the cubic Hermite's, h^4); allow down to 2^3 for the lower terms.
    if (previous_error > 0.0) {
      EXPECT_LT(error, previous_error / 8.0) << steps;
    }
    previous_error = error;
  }
}

TEST(AbsoluteIntegrals, CrossingsOfTheQuadraticModel) {
  std::array<double, 2> z{};
  // h = 1 (dG = the mean). g(0) = 1, g(1) = -1, mean 0: g = 1 - 2 s, one zero at 0.5.
  ASSERT_EQ(AbsoluteIntegrals::crossings(1.0, 1.0, -1.0, 0.0, z), 1);
  EXPECT_DOUBLE_EQ(z[0], 0.5);
  // The same over a step of 0.25 (the integral scales with h): same zero.
  ASSERT_EQ(AbsoluteIntegrals::crossings(0.25, 1.0, -1.0, 0.0, z), 1);
  EXPECT_DOUBLE_EQ(z[0], 0.5);
  ASSERT_EQ(
      AbsoluteIntegrals::crossings(0.25, 0.1875, 0.1875, 0.25 * (1.0 / 3.0 - 0.5 + 0.1875), z), 2);
  // g = (s - 0.25)(s - 0.75): g(0) = g(1) = 0.1875, mean 1/3 - 1/2 + 0.1875.
  ASSERT_EQ(AbsoluteIntegrals::crossings(1.0, 0.1875, 0.1875, 1.0 / 3.0 - 0.5 + 0.1875, z), 2);
  EXPECT_NEAR(z[0], 0.25, 1e-15);
  EXPECT_NEAR(z[1], 0.75, 1e-15);
  // Positive throughout, zero at an end or identically zero: no crossing inside.
  EXPECT_EQ(AbsoluteIntegrals::crossings(1.0, 1.0, 2.0, 1.5, z), 0);
  EXPECT_EQ(AbsoluteIntegrals::crossings(1.0, 0.0, 1.0, 0.5, z), 0);
  EXPECT_EQ(AbsoluteIntegrals::crossings(1.0, 0.0, 0.0, 0.0, z), 0);
  // A double zero (tangent, g = (s - 0.5)^2) does not change the sign: at most
  // one boundary there, and the pieces add up to the signed increment.
  const int n = AbsoluteIntegrals::crossings(1.0, 0.25, 0.25, 1.0 / 3.0 - 0.5 + 0.25, z);
  EXPECT_LE(n, 1);
  EXPECT_NEAR(AbsoluteIntegrals::absolute_increment(2.0, 0.25, 0.25, 1.0, 1.0 + 2.0 / 12.0, z, n),
              2.0 / 12.0, 1e-15);
}

}  // namespace
}  // namespace formtune::detail
