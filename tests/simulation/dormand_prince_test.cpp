// The sampled mode's Dormand–Prince 5(4) (src/simulation/detail/dormand_prince.hpp)
// on problems with known answers, the suite every integrator passes: order of
// the local error, global error under the tolerance, tolerance
// proportionality, stop times hit exactly, restarts across jumps of the
// right-hand side, and the failure statuses.
#include "formtune/simulation/detail/dormand_prince.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace formtune::detail {
namespace {

using Dp2 = DormandPrince<2>;

/// y' = A y with A = [[-alpha, -omega], [omega, -alpha]]: a decaying rotation,
/// exact flow y(t + H) = e^{-alpha H} R(omega H) y(t).
constexpr double kAlpha = 0.3, kOmega = 2.0;
bool spiral(double, const double* y, double* ydot) {
  ydot[0] = -kAlpha * y[0] - kOmega * y[1];
  ydot[1] = kOmega * y[0] - kAlpha * y[1];
  return true;
}
std::array<double, 2> spiral_flow(const std::array<double, 2>& y, double H) {
  const double g = std::exp(-kAlpha * H), c = std::cos(kOmega * H), s = std::sin(kOmega * H);
  return {g * (c * y[0] - s * y[1]), g * (s * y[0] + c * y[1])};
}

/// y' = cos(t) y, y(0) = 1: y = exp(sin t), time-dependent and nonlinear in t.
bool exp_sin(double t, const double* y, double* ydot) {
  ydot[0] = std::cos(t) * y[0];
  return true;
}

/// The local error of one step of size H from the state reached at t0: a
/// loose tolerance lets the controller grow the step tenfold per step, so a
/// few warm-up advances make the next advance one single step of size H.
double local_error(double H) {
  Dp2 rk(1e6, 1e6, 100);
  rk.y() = {1.0, 0.5};
  double t = 0.0;
  for (double dt : {1e-4, 1e-3, 1e-2, 1e-1}) {
    rk.advance(t + dt, spiral);
    t += dt;
  }
  const auto y0 = rk.y();
  const long steps_before = rk.steps();
  EXPECT_EQ(rk.advance(t + H, spiral), Dp2::Status::kOk);
  EXPECT_EQ(rk.steps() - steps_before, 1) << "H = " << H << " was not one step";
  const auto exact = spiral_flow(y0, H);
  return std::hypot(rk.y()[0] - exact[0], rk.y()[1] - exact[1]);
}

TEST(DormandPrince, LocalErrorIsOfOrderSix) {
  // A fifth-order method has local error C H^6: halving H divides it by 64.
  // Measured orders between 5.6 and 6.4 allow the H^7 term at these H
  // (omega H <= 0.8) while excluding order 5 (ratio 32) and 7 (128).
  const double e1 = local_error(0.4), e2 = local_error(0.2), e3 = local_error(0.1);
  ASSERT_GT(e3, 1e-14) << "the error is at round-off: the order cannot be measured";
  const double p12 = std::log2(e1 / e2), p23 = std::log2(e2 / e3);
  RecordProperty("measured_orders", std::to_string(p12) + " " + std::to_string(p23));
  EXPECT_GT(p12, 5.6);
  EXPECT_LT(p12, 6.4);
  EXPECT_GT(p23, 5.6);
  EXPECT_LT(p23, 6.4);
}

TEST(DormandPrince, GlobalErrorFollowsTheTolerance) {
  // Over 10 s of y = exp(sin t) (values in [1/e, e]) the global error stays
  // within 20 local tolerances (error per unit step accumulated over ~10 time
  // constants) and shrinks with the tolerance: tolerance proportionality.
  double previous = 0.0;
  for (double rtol : {1e-4, 1e-6, 1e-8, 1e-10}) {
    DormandPrince<1> rk(rtol, rtol * 1e-2, 100000);
    rk.y() = {1.0};
    ASSERT_EQ(rk.advance(10.0, exp_sin), DormandPrince<1>::Status::kOk);
    const double error = std::abs(rk.y()[0] - std::exp(std::sin(10.0)));
    EXPECT_LT(error, 20.0 * rtol * std::exp(1.0)) << "rtol " << rtol;
    if (previous > 0.0) {
      EXPECT_LT(error, previous / 10.0) << "rtol " << rtol;
    }
    previous = error;
  }
}

TEST(DormandPrince, StepCountScalesAsTheFifthRootOfTheTolerance) {
  // Error per step ~ h^5 (error-per-step control of a 5th-order pair): 100x
  // tighter tolerance -> 100^(1/5) = 2.5x more steps. Allow 2.0x–3.2x.
  long steps[2];
  int i = 0;
  for (double rtol : {1e-6, 1e-8}) {
    Dp2 rk(rtol, rtol, 100000);
    rk.y() = {1.0, 0.0};
    ASSERT_EQ(rk.advance(20.0, spiral), Dp2::Status::kOk);
    steps[i++] = rk.steps();
  }
  const double ratio = static_cast<double>(steps[1]) / steps[0];
  RecordProperty("step_ratio", std::to_string(ratio));
  EXPECT_GT(ratio, 2.0);
  EXPECT_LT(ratio, 3.2);
}

TEST(DormandPrince, StopTimesAreReachedExactly) {
  Dp2 rk(1e-8, 1e-10, 100000);
  rk.y() = {1.0, 0.0};
  const double Ts = 0.1;
  for (int k = 1; k <= 50; ++k) {
    const double t_k = k * Ts;
    rk.restart(rk.t());
    ASSERT_EQ(rk.advance(t_k, spiral), Dp2::Status::kOk);
    EXPECT_EQ(rk.t(), t_k);  // bitwise: the sampled loop's t_k
  }
  const auto exact = spiral_flow({1.0, 0.0}, 5.0);
  EXPECT_NEAR(rk.y()[0], exact[0], 1e-8);
  EXPECT_NEAR(rk.y()[1], exact[1], 1e-8);
}

TEST(DormandPrince, RestartsAcrossJumpsOfTheRightHandSideAreExact) {
  // y' = u_k, held on [t_k, t_k+1): the exact solution is piecewise linear,
  // which a Runge–Kutta step integrates without error once each segment
  // starts afresh (a step across the jump would smear it).
  DormandPrince<1> rk(1e-10, 1e-12, 1000);
  rk.y() = {0.0};
  double u = 0.0, exact = 0.0;
  auto held = [&u](double, const double*, double* ydot) {
    ydot[0] = u;
    return true;
  };
  for (int k = 0; k < 20; ++k) {
    u = (k % 2 == 0) ? 3.0 : -1.0 + 0.25 * k;
    rk.restart(0.05 * k);
    ASSERT_EQ(rk.advance(0.05 * (k + 1), held), DormandPrince<1>::Status::kOk);
    exact += 0.05 * u;
  }
  EXPECT_NEAR(rk.y()[0], exact, 1e-13);
  EXPECT_EQ(rk.restarts(), 20);
}

TEST(DormandPrince, ReportsARightHandSideFailure) {
  Dp2 rk(1e-8, 1e-10, 1000);
  rk.y() = {1.0, 0.0};
  auto failing = [](double t, const double* y, double* ydot) {
    spiral(t, y, ydot);
    return t < 0.5;
  };
  EXPECT_EQ(rk.advance(1.0, failing), Dp2::Status::kRhsFailed);
  EXPECT_LT(rk.t(), 0.5);
}

TEST(DormandPrince, BoundsTheStepsOfOneCall) {
  // A stiff decay y' = -1e6 y forces steps of ~3e-6: 1 s needs far more than 100.
  DormandPrince<1> rk(1e-8, 1e-10, 100);
  rk.y() = {1.0};
  auto stiff = [](double, const double* y, double* ydot) {
    ydot[0] = -1e6 * y[0];
    return true;
  };
  EXPECT_EQ(rk.advance(1.0, stiff), DormandPrince<1>::Status::kTooManySteps);
  EXPECT_LE(rk.steps(), 100);
}

TEST(DormandPrince, OnStepSeesEachStartAndEveryAcceptedStep) {
  // IAE and ITAE are accumulated from these calls (absolute_integrals.hpp):
  // each segment's start with its fresh first derivative (a step of length
  // 0), then every accepted step's end with the FSAL derivative there.
  Dp2 rk(1e-8, 1e-10, 10000);
  rk.y() = {1.0, 0.5};
  long calls = 0, starts = 0;
  double last_t = -1.0;
  auto on_step = [&](double t, const Dp2::State& y, const Dp2::State& ydot) {
    ++calls;
    if (t == last_t) ++starts;
    EXPECT_GE(t, last_t);
    double f[2];
    spiral(t, y.data(), f);
    EXPECT_EQ(ydot[0], f[0]);  // the derivative at (t, y) itself
    EXPECT_EQ(ydot[1], f[1]);
    last_t = t;
  };
  double t = 0.0;
  for (double t_next : {0.5, 1.0, 2.5}) {
    rk.restart(t);
    ASSERT_EQ(rk.advance(t_next, spiral, on_step), Dp2::Status::kOk);
    EXPECT_EQ(last_t, t_next);  // the last call is at the stop time
    t = t_next;
  }
  EXPECT_EQ(calls, rk.steps() + rk.restarts());
  EXPECT_EQ(starts, 2);  // the restarts at 0.5 and 1.0 repeat the last step's end
}

}  // namespace
}  // namespace formtune::detail
