// Anti-windup by conditional integration (controller.anti_windup:
// conditional, docs/model.md §1.4), in both modes: the hold rules on the
// integrators, the continuous Udot_c along the held flow, results bit for bit
// unchanged while the saturation never binds, and bounded integrals with a
// smaller ISE while it binds.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "formtune/controllers/sampled_controller.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/simulation/continuous_control.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune {
namespace {

/// paper-exp1 (optionally shortened and sampled) with a command saturation.
Scenario saturated(std::string_view cascade, Saturation limits, bool anti_windup,
                   double duration_s = 50.0, double sample_time_s = 0.0) {
  Scenario s = load_scenario("paper-exp1", std::string(cascade));
  s.simulation.duration_s = duration_s;
  if (sample_time_s > 0.0) s.simulation.sample_time_s = sample_time_s;
  s.robot.saturation = limits;
  s.controller.anti_windup = anti_windup;
  return s;
}

/// The largest |z| of a run's trace.
double largest(const SimulationResult& r, bool z_V) {
  double m = 0.0;
  for (const TraceSample& row : r.trace)
    m = std::max(m, (z_V ? row.z_V : row.z_F).cwiseAbs().maxCoeff());
  return m;
}

TEST(AntiWindup, NeedsASaturationAndAKnownMode) {
  Scenario s = load_scenario("paper-exp1", std::string("smc-smcv"));
  s.controller.anti_windup = true;
  EXPECT_THAT(s.validate(),
              ::testing::HasSubstr("controller.anti_windup: expected robot.saturation too"));
  CascadeConfig c = cascade_config(s);
  EXPECT_THROW(CascadeController{c}, InputError);
}

TEST(AntiWindup, TheContinuousStepHoldsZfAndDifferentiatesAlongTheHeldFlow) {
  // Limits that the start's commands exceed (|U_ref| reaches 6 rad/s there).
  const Scenario s = saturated("smc-smcv", {0.3, 0.5}, true);
  const CascadeController controller(cascade_config(s));
  FormationState x;
  x.h << 10.5, 1.5, 9.5, 0.0, 11.5, -0.5;
  x.psi << 1.4, 1.7, 1.2;
  x.U << 0.3, 0.2, 0.25, -0.4, 0.35, 0.1;
  Vec6 z_F, z_V;
  z_F << 0.1, -0.2, 0.05, 0.3, -0.1, 0.02;
  // z_V,6 = 2 clamps robot 3's w_ref at +w_max while p~_6 < 0 pulls it back:
  // that integrator keeps integrating, the five others are held.
  z_V << 0.2, -0.1, 0.0, 0.4, -0.3, 2.0;
  const double t = 7.0;
  ControlOutput out;
  step_continuous(controller, x, z_F, z_V, evaluate_reference(s.reference, t), out);
  ASSERT_EQ(out.degeneracy, FormationDegeneracy::kNone);
  ASSERT_GT(out.U_excess.cwiseAbs().maxCoeff(), 0.0) << "the test state must saturate";
  EXPECT_TRUE(out.z_F_held);
  // Udot_c is the derivative along the flow with zdot_F = 0: central
  // differences with h moving and z_F fixed (truncation ~1e-9, as in cascade_test).
  const double eps = 1e-5;
  ControlOutput plus, minus;
  FormationState xp = x, xm = x;
  const Vec6 hdot = robot_point_velocities<double>(x.psi, x.U, s.robot.a_m);
  xp.h += eps * hdot, xm.h -= eps * hdot;
  for (int i = 0; i < 3; ++i) xp.psi(i) += eps * x.U(2 * i + 1), xm.psi(i) -= eps * x.U(2 * i + 1);
  controller.outer_double(xp, z_F, evaluate_reference(s.reference, t + eps), plus);
  controller.outer_double(xm, z_F, evaluate_reference(s.reference, t - eps), minus);
  const Vec6 fd = (plus.U_c - minus.U_c) / (2 * eps);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(out.Udot_c(k), fd(k), 1e-6 * (1 + std::abs(fd(k)))) << k;
  // Without anti-windup z_F integrates, and Udot_c carries its q~ term.
  Scenario free = s;
  free.controller.anti_windup = false;
  ControlOutput integrating;
  step_continuous(CascadeController(cascade_config(free)), x, z_F, z_V,
                  evaluate_reference(s.reference, t), integrating);
  EXPECT_FALSE(integrating.z_F_held);
  EXPECT_GT((integrating.Udot_c - out.Udot_c).norm(), 1e-3);

  // The right-hand side: zdot_F = 0; zdot_V,k = 0 exactly where command k is
  // clamped on the side p~_k pushes it to, else p~_k.
  detail::ClosedLoop loop(s);
  double y[detail::kLoopStates], ydot[detail::kLoopStates];
  for (int i = 0; i < 3; ++i) {
    y[5 * i] = x.h(2 * i), y[5 * i + 1] = x.h(2 * i + 1), y[5 * i + 2] = x.psi(i);
    y[5 * i + 3] = x.U(2 * i), y[5 * i + 4] = x.U(2 * i + 1);
  }
  for (int j = 0; j < 6; ++j)
    y[detail::kRobotStates + j] = z_F(j), y[detail::kRobotStates + 6 + j] = z_V(j);
  ASSERT_TRUE(loop.continuous_rhs(t, y, ydot));
  int held = 0;
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(ydot[detail::kRobotStates + k], 0.0);
    const double p_error = out.U_c(k) - x.U(k);
    const bool outward = out.U_excess(k) * p_error > 0.0;
    held += outward;
    EXPECT_EQ(ydot[detail::kRobotStates + 6 + k], outward ? 0.0 : p_error) << k;
  }
  EXPECT_GT(held, 0) << "the test state must hold some z_V";
  EXPECT_LT(held, 6) << "and integrate others";
}

TEST(AntiWindup, TheSampledControllerSkipsTheStepsWhileTheHeldCommandIsClamped) {
  const double Ts = 0.05;
  const Scenario s = saturated("smc-smcv", {0.3, 0.5}, true, 2.0, Ts);
  SampledController held(cascade_config(s), Ts);
  Scenario free_scenario = s;
  free_scenario.controller.anti_windup = false;
  SampledController free(cascade_config(free_scenario), Ts);
  const std::vector<RobotState> robots = s.initial;  // the preset's start, at rest
  const ReferenceSample r0 = evaluate_reference(s.reference, 0.0),
                        r1 = evaluate_reference(s.reference, Ts);
  // k = 0: nothing was held before, both integrate alike.
  const ControlOutput first = held.step(0.0, robots, r0);
  free.step(0.0, robots, r0);
  EXPECT_EQ(held.z_F(), free.z_F());
  EXPECT_EQ(held.z_V(), free.z_V());
  ASSERT_GT(first.U_excess.cwiseAbs().maxCoeff(), 0.0) << "the start's command must saturate";
  // k = 1: the held command is clamped, so z_F takes no step, and z_V,k none
  // where command k is clamped on the side p~_k pushes it to.
  const Vec6 z_F0 = held.z_F(), z_V0 = held.z_V();
  const ControlOutput& second = held.step(Ts, robots, r1);
  EXPECT_TRUE(second.z_F_held);
  EXPECT_EQ(held.z_F(), z_F0);
  for (int k = 0; k < 6; ++k) {
    const double p_error = second.U_c(k) - robots[k / 2](3 + k % 2);
    EXPECT_EQ(held.z_V()(k), first.U_excess(k) * p_error > 0.0 ? z_V0(k) : z_V0(k) + Ts * p_error)
        << k;
  }
  free.step(Ts, robots, r1);
  EXPECT_NE(free.z_F(), z_F0);
  // reset() forgets what was clamped.
  held.reset();
  held.step(0.0, robots, r0);
  EXPECT_EQ(held.z_F(), z_F0);
}

class NonBindingSaturation : public ::testing::TestWithParam<std::string_view> {};

TEST_P(NonBindingSaturation, GivesBitIdenticalRunsWithAndWithoutAntiWindup) {
  // |U_ref| stays below 7 on paper-exp1: limits of 100 never clamp, so the
  // hold rules never fire and every operation is the same.
  for (double Ts : {0.0, 0.05}) {
    SimulateOptions options;
    options.record_trace = true;
    const SimulationResult off =
        simulate(saturated(GetParam(), {100, 100}, false, 20.0, Ts), options);
    const SimulationResult on =
        simulate(saturated(GetParam(), {100, 100}, true, 20.0, Ts), options);
    ASSERT_TRUE(off.ok() && on.ok()) << off.message << on.message;
    EXPECT_EQ(on.metrics.ise, off.metrics.ise) << Ts;
    EXPECT_EQ(on.metrics.iae, off.metrics.iae) << Ts;
    EXPECT_EQ(on.metrics.effort, off.metrics.effort) << Ts;
    EXPECT_EQ(on.steps, off.steps) << Ts;
    for (int i = 0; i < 3; ++i) EXPECT_EQ(on.final_robots[i], off.final_robots[i]) << Ts;
    ASSERT_EQ(on.trace.size(), off.trace.size());
    EXPECT_EQ(on.trace.back().z_V, off.trace.back().z_V) << Ts;
  }
}

INSTANTIATE_TEST_SUITE_P(AllCascades, NonBindingSaturation, ::testing::ValuesIn(kCascadeNames),
                         [](const auto& info) {
                           std::string n(info.param);
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

TEST(AntiWindup, CascadesThatReadNoIntegralAreUntouchedEvenWhenClamped) {
  // pd reads neither z_F nor z_V, pd-di neither: nothing is held, to the bit.
  for (const char* cascade : {"pd", "pd-di"})
    for (double Ts : {0.0, 0.05}) {
      const SimulationResult off = simulate(saturated(cascade, {0.5, 1.0}, false, 20.0, Ts));
      const SimulationResult on = simulate(saturated(cascade, {0.5, 1.0}, true, 20.0, Ts));
      ASSERT_TRUE(off.ok() && on.ok()) << off.message << on.message;
      EXPECT_EQ(on.metrics.ise, off.metrics.ise) << cascade << " " << Ts;
      EXPECT_EQ(on.steps, off.steps) << cascade << " " << Ts;
    }
}

TEST(AntiWindup, BindingSaturationKeepsTheIntegralsBoundedAndLowersTheIse) {
  // smc-smcv at |u_ref| <= 0.5 m/s, |w_ref| <= 1 rad/s, in both modes.
  // Measured (continuous / Ts = 0.05): max |z_V| 23.7 / 23.8 without, 0.0002
  // / 0.21 with; max |z_F| 1.47 / 1.47 without, 0.038 / 0.033 with; summed
  // ISE 5.01 / 5.29 without, 0.945 / 0.974 with. The bounds leave a wide margin.
  for (double Ts : {0.0, 0.05}) {
    SimulateOptions options;
    options.record_trace = true;
    const SimulationResult off =
        simulate(saturated("smc-smcv", {0.5, 1.0}, false, 50.0, Ts), options);
    const SimulationResult on =
        simulate(saturated("smc-smcv", {0.5, 1.0}, true, 50.0, Ts), options);
    ASSERT_TRUE(off.ok() && on.ok()) << off.message << on.message;
    EXPECT_LT(largest(on, true), 0.1 * largest(off, true)) << "z_V, Ts = " << Ts;
    EXPECT_LT(largest(on, false), 0.1 * largest(off, false)) << "z_F, Ts = " << Ts;
    EXPECT_LT(on.metrics.ise.sum(), 0.5 * off.metrics.ise.sum()) << "Ts = " << Ts;
  }
}

}  // namespace
}  // namespace formtune
