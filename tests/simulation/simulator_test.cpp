// The closed loop (docs/model.md §5–§6): a contract suite over the six cascades,
// integrator accuracy against tighter tolerances, sampled → continuous
// convergence, the DI velocity-error law in closed form, disturbances,
// saturation and degenerate starts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>

#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune {
namespace {

double max_relative_difference(const Vec6& a, const Vec6& b) {
  double worst = 0.0;
  for (int k = 0; k < 6; ++k) worst = std::max(worst, std::abs(a(k) - b(k)) / std::abs(b(k)));
  return worst;
}

Vec6 initial_error(const Scenario& s) {
  Vec6 h;
  for (int i = 0; i < 3; ++i) h.segment<2>(2 * i) = s.initial[i].head<2>();
  Vec6 e = evaluate_reference(s.reference, 0.0).q_d - formation_q<double>(h);
  e(kTheta) = wrap_angle(e(kTheta));
  return e;
}

Vec6 final_error(const Scenario& s, const SimulationResult& r) {
  Vec6 e = evaluate_reference(s.reference, r.final_time_s).q_d - r.final_q;
  e(kTheta) = wrap_angle(e(kTheta));
  return e;
}

class CascadeContractTest : public ::testing::TestWithParam<std::string_view> {};

TEST_P(CascadeContractTest, DrivesTheFormationErrorDownFromThePresetStart) {
  // paper-exp1 only: under exp2's disturbance the uncompensated cascades do
  // not recover (the paper's point), so "down" would not be a contract there.
  for (const char* preset : {"paper-exp1"}) {
    const Scenario s = load_scenario(preset, std::string(GetParam()));
    const SimulationResult r = simulate(s);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT(final_error(s, r).norm(), 0.1 * initial_error(s).norm()) << preset;
    EXPECT_TRUE((r.metrics.ise.array() > 0).all());
    EXPECT_GT(r.metrics.effort, 0.0);
    EXPECT_DOUBLE_EQ(r.final_time_s, s.simulation.duration_s);
  }
}

TEST_P(CascadeContractTest, FollowsAStraightLineInBothModes) {
  // docs/model.md §3.5: paper-exp1's robots and shape, the centroid on a line
  // from near their centroid, heading 30° off their initial heading.
  for (const bool sampled : {false, true}) {
    Scenario s = load_scenario("paper-exp1", std::string(GetParam()));
    s.reference.type = PathType::kLine;
    s.reference.line_x0_m = 10.0;
    s.reference.line_y0_m = 0.0;
    s.reference.line_ux = 0.5;
    s.reference.line_uy = std::sqrt(3.0) / 2.0;
    s.reference.line_speed_m_per_s = 0.1;
    if (sampled) s.simulation.sample_time_s = 0.1;
    ASSERT_EQ(s.validate(), "");
    const SimulationResult r = simulate(s);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT(final_error(s, r).norm(), 0.1 * initial_error(s).norm()) << sampled;
    // Where the line is at the end: the centroid within 0.1 m of it.
    const double T = s.simulation.duration_s;
    EXPECT_NEAR(r.final_q(kXc), 10.0 + 0.1 * T * 0.5, 0.1) << sampled;
    EXPECT_NEAR(r.final_q(kYc), 0.1 * T * std::sqrt(3.0) / 2.0, 0.1) << sampled;
  }
}

/// The reference sampled into waypoints every `spacing_s` over [0, T] (the
/// run exactly, no row beyond it), with times: docs/model.md §3.7.
ReferenceSpec sampled_into_waypoints(const ReferenceSpec& ref, double duration_s,
                                     double spacing_s) {
  std::vector<double> t;
  const int rows = static_cast<int>(std::lround(duration_s / spacing_s));
  for (int i = 0; i <= rows; ++i) t.push_back(i * spacing_s);
  return sampled_as_waypoints(ref, t);
}

TEST_P(CascadeContractTest, WaypointsSampledFromThePaperPathsGiveTheirResults) {
  // docs/model.md §3.7: the paper's circle sampled once a second, and a
  // figure-eight (rate 0.05 rad/s, starting at the robots' centroid) every
  // 0.5 s, give the analytic path's ISE to 1e-6 relative and its effort
  // likewise, in both modes. Continuous runs at rtol 1e-9: at the default
  // 1e-8 the integrator's own step-sequence noise on the smallest ISE
  // (theta's, ~4e-5) is 1.5e-6 (measured), the spline's error is below 1e-7.
  struct Case {
    PathType type;
    double rate_rad_per_s, center_x_m, center_y_m, spacing_s;
  };
  for (const Case c : {Case{PathType::kCircle, 0.01, 1.0, 1.0, 1.0},
                       Case{PathType::kLemniscate, 0.05, 10.5, 1.0 / 3.0, 0.5}}) {
    for (const bool sampled : {false, true}) {
      Scenario analytic = load_scenario("paper-exp1", std::string(GetParam()));
      analytic.reference.type = c.type;
      analytic.reference.rate_rad_per_s = c.rate_rad_per_s;
      analytic.reference.center_x_m = c.center_x_m;
      analytic.reference.center_y_m = c.center_y_m;
      if (sampled) {
        analytic.simulation.sample_time_s = 0.05;
      } else {
        analytic.simulation.rtol = 1e-9;
        analytic.simulation.atol = 1e-12;
      }
      Scenario waypoints = analytic;
      waypoints.reference =
          sampled_into_waypoints(analytic.reference, analytic.simulation.duration_s, c.spacing_s);
      ASSERT_EQ(waypoints.validate(), "");
      const SimulationResult a = simulate(analytic), w = simulate(waypoints);
      ASSERT_TRUE(a.ok() && w.ok()) << a.message << w.message;
      const std::string label = std::string(c.type == PathType::kCircle ? "circle" : "lemniscate") +
                                (sampled ? ", sampled" : ", continuous");
      EXPECT_LT(max_relative_difference(w.metrics.ise, a.metrics.ise), 1e-6) << label;
      EXPECT_NEAR(w.metrics.effort, a.metrics.effort, 1e-6 * a.metrics.effort) << label;
    }
  }
}

TEST_P(CascadeContractTest, IseAgreesWithARunAtThousandfoldTighterTolerances) {
  // docs/model.md §5: at the defaults every ISE agrees with a 1000× tighter run
  // to 1e-5; so do IAE and ITAE (accumulated from the signed integrals,
  // docs/model.md §6; measured within 3e-6) and the effort.
  for (const char* preset : {"paper-exp1", "paper-exp2"}) {
    Scenario s = load_scenario(preset, std::string(GetParam()));
    const SimulationResult nominal = simulate(s);
    s.simulation.rtol *= 1e-3;
    s.simulation.atol *= 1e-3;
    const SimulationResult tight = simulate(s);
    ASSERT_TRUE(nominal.ok() && tight.ok());
    EXPECT_LT(max_relative_difference(nominal.metrics.ise, tight.metrics.ise), 1e-5) << preset;
    EXPECT_LT(max_relative_difference(nominal.metrics.iae, tight.metrics.iae), 1e-5) << preset;
    EXPECT_LT(max_relative_difference(nominal.metrics.itae, tight.metrics.itae), 1e-5) << preset;
    EXPECT_NEAR(nominal.metrics.effort, tight.metrics.effort, 1e-5 * tight.metrics.effort);
  }
}

TEST_P(CascadeContractTest, SampledIseAgreesWithTighterTolerancesToo) {
  Scenario s = load_scenario("paper-exp2", std::string(GetParam()));
  s.simulation.sample_time_s = 0.1;
  s.disturbance->time_s = 50.05;  // between two samples
  const SimulationResult nominal = simulate(s);
  s.simulation.rtol *= 1e-3;
  s.simulation.atol *= 1e-3;
  const SimulationResult tight = simulate(s);
  ASSERT_TRUE(nominal.ok() && tight.ok()) << nominal.message;
  EXPECT_LT(max_relative_difference(nominal.metrics.ise, tight.metrics.ise), 1e-5);
  EXPECT_LT(max_relative_difference(nominal.metrics.iae, tight.metrics.iae), 1e-5);
  EXPECT_LT(max_relative_difference(nominal.metrics.itae, tight.metrics.itae), 1e-5);
}

TEST_P(CascadeContractTest, RunsAreBitwiseReproducible) {
  Scenario s = load_scenario("paper-exp1", std::string(GetParam()));
  s.simulation.duration_s = 10;
  const SimulationResult a = simulate(s), b = simulate(s);
  EXPECT_EQ(a.metrics.ise, b.metrics.ise);
  EXPECT_EQ(a.steps, b.steps);
}

INSTANTIATE_TEST_SUITE_P(AllCascades, CascadeContractTest, ::testing::ValuesIn(kCascadeNames),
                         [](const auto& info) {
                           std::string n(info.param);
                           for (char& c : n) c = c == '-' ? '_' : c;
                           return n;
                         });

TEST(SimulatorTest, SampledModeApproachesContinuousModeAsTsShrinks) {
  Scenario s = load_scenario("paper-exp1", std::string("pd"));
  s.simulation.duration_s = 20;
  const SimulationResult continuous = simulate(s);
  double previous = 1e300;
  for (double Ts : {0.04, 0.01, 0.0025}) {
    s.simulation.sample_time_s = Ts;
    const SimulationResult sampled = simulate(s);
    ASSERT_TRUE(sampled.ok());
    const double gap = max_relative_difference(sampled.metrics.ise, continuous.metrics.ise);
    // A zero-order hold is first order in Ts: quartering Ts must shrink the gap ~4×.
    if (previous < 1e300) {
      EXPECT_LT(gap, 0.35 * previous) << "Ts = " << Ts;
      EXPECT_GT(gap, 0.15 * previous) << "Ts = " << Ts;
    }
    previous = gap;
  }
  EXPECT_LT(previous, 0.03);
}

TEST(SimulatorTest, InverseDynamicsVelocityErrorFollowsItsClosedForm) {
  // With phi_model = phi and no disturbance, e = U_c - U_r obeys
  // de/dt = -QD tanh(e), whose solution is sinh(e(t)) = sinh(e(0)) exp(-QD t).
  Scenario s = load_scenario("paper-exp1", std::string("pd-di"));
  s.simulation.duration_s = 1.0;
  s.controller.gains.QD << 3.0, 5.0;
  SimulateOptions options;
  options.record_trace = true;
  options.trace_interval_s = 0.05;
  const SimulationResult r = simulate(s, options);
  ASSERT_TRUE(r.ok());
  ASSERT_GE(r.trace.size(), 20u);
  const TraceSample& first = r.trace.front();
  for (const TraceSample& row : r.trace) {
    for (int i = 0; i < 3; ++i) {
      for (int c = 0; c < 2; ++c) {
        const int k = 2 * i + c;
        const double e0 = first.U_c(k) - first.robots[i](3 + c);
        const double e = row.U_c(k) - row.robots[i](3 + c);
        const double expected = std::sinh(e0) * std::exp(-s.controller.gains.QD(c) * row.t_s);
        EXPECT_NEAR(std::sinh(e), expected, 1e-6 * (1 + std::abs(std::sinh(e0))))
            << "t = " << row.t_s << " k = " << k;
      }
    }
  }
}

TEST(SimulatorTest, DisturbanceAtOrAfterTheEndIsRefused) {
  // It could have no effect: a scenario that says so is a mistake (docs/model.md §5.3).
  Scenario exp2 = load_scenario("paper-exp2");
  for (double duration : {50.0, 40.0}) {  // disturbance at t = 50 = duration, then after it
    exp2.simulation.duration_s = duration;
    EXPECT_THAT(exp2.validate(),
                ::testing::HasSubstr("disturbance.time: expected a time before the end"));
    EXPECT_THROW(simulate(exp2), InputError);
  }
}

TEST(SimulatorTest, UnitDisturbanceOnlyRestartsTheIntegrator) {
  for (bool sampled : {false, true}) {
    Scenario s = load_scenario("paper-exp1");
    if (sampled) s.simulation.sample_time_s = 0.1;
    const SimulationResult plain = simulate(s);
    s.disturbance = Disturbance{23.456, Phi::Ones()};
    const SimulationResult restarted = simulate(s);
    ASSERT_TRUE(plain.ok() && restarted.ok());
    EXPECT_EQ(restarted.restarts, plain.restarts + 1);
    // Same trajectory up to the integrators' tolerance.
    EXPECT_LT(max_relative_difference(restarted.metrics.ise, plain.metrics.ise), 1e-6);
  }
}

TEST(SimulatorTest, DisturbanceRaisesTheErrorOfAnUncompensatedCascade) {
  Scenario s = load_scenario("paper-exp2", std::string("pd"));
  const SimulationResult disturbed = simulate(s);
  s.disturbance.reset();
  const SimulationResult calm = simulate(s);
  EXPECT_GT(disturbed.metrics.ise(kXc), 5 * calm.metrics.ise(kXc));
}

TEST(SimulatorTest, SaturationBoundsEveryCommandSent) {
  for (bool sampled : {false, true}) {
    Scenario s = load_scenario("paper-exp1", std::string("pd-smcv"));
    s.robot.saturation = Saturation{0.3, 0.5};
    s.simulation.duration_s = 10;
    if (sampled) s.simulation.sample_time_s = 0.05;
    SimulateOptions options;
    options.record_trace = true;
    const SimulationResult r = simulate(s, options);
    ASSERT_TRUE(r.ok()) << r.message;
    double max_u = 0, max_w = 0;
    for (const auto& row : r.trace)
      for (int i = 0; i < 3; ++i) {
        max_u = std::max(max_u, std::abs(row.U_ref(2 * i)));
        max_w = std::max(max_w, std::abs(row.U_ref(2 * i + 1)));
      }
    EXPECT_LE(max_u, 0.3);
    EXPECT_LE(max_w, 0.5);
    EXPECT_DOUBLE_EQ(max_w, 0.5);  // the start asks for more than w_max
  }
}

TEST(SimulatorTest, EffortOfASaturatedPdRunIsBoundedByTheLimits) {
  // ∫|U_ref|² dt <= 3 (u_max² + w_max²) T: a bound the quadrature must respect.
  Scenario s = load_scenario("paper-exp1", std::string("pd"));
  s.robot.saturation = Saturation{0.2, 0.3};
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(r.ok());
  EXPECT_LE(r.metrics.effort, 3 * (0.04 + 0.09) * 50);
}

TEST(SimulatorTest, CollinearStartFailsWithTimeAndReason) {
  for (bool sampled : {false, true}) {
    Scenario s = load_scenario("paper-exp1");
    if (sampled) s.simulation.sample_time_s = 0.1;
    s.initial[0](0) = 0;
    s.initial[0](1) = 0;
    s.initial[1](0) = 1;
    s.initial[1](1) = 0;
    s.initial[2](0) = 2;
    s.initial[2](1) = 0;
    const SimulationResult r = simulate(s);
    EXPECT_EQ(r.status, SimulationStatus::kDegenerateFormation);
    EXPECT_NE(r.message.find("t = 0 s"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("collinear"), std::string::npos) << r.message;
    // The hint: robot 3 is on the line through robots 1 and 2; the shape
    // (d2 = 2, beta = pi/3) puts it 2 sin(pi/3) = 1.73 m off.
    EXPECT_NE(r.message.find("; at the start robot 3 is 0 m off the line through robots 1 and 2, "
                             "where the reference shape puts it d2 sin(beta) = 1.73 m off: move "
                             "robot 2 or 3 off that line (initial[1], initial[2])"),
              std::string::npos)
        << r.message;
  }
  // Robot 3 slightly off the line (sin(beta) < 1e-6 still): the distance said.
  Scenario s = load_scenario("paper-exp1");
  s.initial[0].head<2>() << 0, 0;
  s.initial[1].head<2>() << 1, 0;
  s.initial[2].head<2>() << 2, 1e-7;
  const SimulationResult r = simulate(s);
  EXPECT_NE(r.message.find("robot 3 is 1e-07 m off"), std::string::npos) << r.message;
}

TEST(SimulatorTest, TraceHasTheScheduledRows) {
  Scenario s = load_scenario("paper-exp2");
  s.simulation.duration_s = 60.05;
  SimulateOptions options;
  options.record_trace = true;
  options.trace_interval_s = 0.5;
  const SimulationResult r = simulate(s, options);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.trace.size(), 122u);  // 0, 0.5, …, 60.0 and the end 60.05
  EXPECT_DOUBLE_EQ(r.trace.back().t_s, 60.05);
  EXPECT_NEAR(r.trace[100].t_s, 50.0, 1e-12);
}

TEST(SimulatorTest, InvalidScenarioThrowsInputError) {
  Scenario s = load_scenario("paper-exp1");
  s.simulation.sample_time_s = 0.3;  // 50 / 0.3 is not whole
  EXPECT_THROW(simulate(s), InputError);
}

}  // namespace
}  // namespace formtune

namespace formtune {
namespace {

TEST(SimulatorWorkLimitTest, MaxStepsEndsTheRunDeterministically) {
  for (bool sampled : {false, true}) {
    Scenario s = load_scenario("paper-exp1");
    if (sampled) s.simulation.sample_time_s = 0.1;
    const SimulationResult full = simulate(s);
    ASSERT_TRUE(full.ok());
    SimulateOptions limited;
    limited.max_steps = full.steps / 2;
    const SimulationResult a = simulate(s, limited), b = simulate(s, limited);
    EXPECT_EQ(a.status, SimulationStatus::kIntegratorFailure);
    EXPECT_NE(a.message.find("too much work"), std::string::npos) << a.message;
    EXPECT_EQ(a.failure_time_s, b.failure_time_s);  // no clock involved
    limited.max_steps = full.steps + 1;
    const SimulationResult enough = simulate(s, limited);
    ASSERT_TRUE(enough.ok()) << enough.message;
    EXPECT_EQ(enough.metrics.ise, full.metrics.ise);  // the limit does not change the run
  }
}

TEST(SimulatorWorkLimitTest, StopFlagIsSeenInsideTheIntegration) {
  std::atomic<bool> stop{true};
  SimulateOptions options;
  options.stop = &stop;
  for (bool sampled : {false, true}) {
    Scenario s = load_scenario("paper-exp1");
    if (sampled) s.simulation.sample_time_s = 0.1;
    EXPECT_EQ(simulate(s, options).status, SimulationStatus::kInterrupted);
  }
}

}  // namespace
}  // namespace formtune

// The closed loop under conditions that once gave wrong numbers with exit
// 0: a trace must not change the integration (bit-identical metrics, steps
// and failure time), a closed loop that blows up ends as "diverged", and
// sizes that would hang are refused up front.
namespace formtune {
namespace {

using ::testing::HasSubstr;

bool same_bits(const Vec6& a, const Vec6& b) {
  for (int j = 0; j < 6; ++j)
    if (std::bit_cast<std::uint64_t>(a(j)) != std::bit_cast<std::uint64_t>(b(j))) return false;
  return true;
}

void expect_trace_invariant(const Scenario& s, SimulateOptions options, const char* what) {
  SCOPED_TRACE(what);
  const SimulationResult plain = simulate(s, options);
  for (double interval : {0.1, 0.0137, 1.0}) {
    options.record_trace = true;
    options.trace_interval_s = interval;
    const SimulationResult traced = simulate(s, options);
    EXPECT_EQ(traced.status, plain.status);
    EXPECT_EQ(traced.message, plain.message);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(traced.failure_time_s),
              std::bit_cast<std::uint64_t>(plain.failure_time_s));
    EXPECT_EQ(traced.steps, plain.steps);
    EXPECT_EQ(traced.rhs_evaluations, plain.rhs_evaluations);
    EXPECT_TRUE(same_bits(traced.metrics.ise, plain.metrics.ise)) << interval;
    EXPECT_TRUE(same_bits(traced.metrics.itae, plain.metrics.itae)) << interval;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(traced.metrics.effort),
              std::bit_cast<std::uint64_t>(plain.metrics.effort));
    ASSERT_FALSE(traced.trace.empty());
    // The rows are on the grid (and end at the last time reached).
    EXPECT_EQ(traced.trace.front().t_s, 0.0);
    if (plain.ok()) {
      EXPECT_EQ(traced.trace.back().t_s, s.simulation.duration_s);
      EXPECT_NEAR(traced.trace[1].t_s, interval, 1e-12);
    }
  }
}

TEST(TraceInvariance, ContinuousRunsAreBitIdenticalWithAndWithoutATrace) {
  // A success through a restart (the disturbance of paper-exp2)…
  expect_trace_invariant(load_scenario("paper-exp2"), {}, "paper-exp2");
  // …a failure by the step budget in the middle of the run…
  SimulateOptions budget;
  budget.max_steps = 400;
  const SimulationResult cut = simulate(load_scenario("paper-exp1"), budget);
  ASSERT_EQ(cut.status, SimulationStatus::kIntegratorFailure);
  ASSERT_GT(cut.failure_time_s, 0.5);  // in the middle of the run
  expect_trace_invariant(load_scenario("paper-exp1"), budget, "max_steps");
  // …and a divergence.
  Scenario tight = load_scenario("paper-exp1");
  tight.simulation.max_command = 1.0;
  ASSERT_EQ(simulate(tight).status, SimulationStatus::kDiverged);
  expect_trace_invariant(tight, {}, "diverged");
}

TEST(TraceInvariance, TraceRowsInterpolateTheSolution) {
  // At a row the state is the dense output there: compare with a run that
  // ends exactly at that time (a tolerance-level difference, rtol 1e-8).
  Scenario s = load_scenario("paper-exp1");
  SimulateOptions options;
  options.record_trace = true;
  options.trace_interval_s = 0.37;
  const SimulationResult traced = simulate(s, options);
  ASSERT_TRUE(traced.ok());
  const TraceSample& row = traced.trace[27];  // t = 9.99
  s.simulation.duration_s = row.t_s;
  const SimulationResult shorter = simulate(s);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 5; ++k)
      EXPECT_NEAR(row.robots[i](k), shorter.final_robots[i](k), 1e-5) << i << k;
}

TEST(Divergence, ABlownUpClosedLoopIsAFailureNotASuccess) {
  for (bool sampled : {false, true}) {
    Scenario s = load_scenario("paper-exp1");
    if (sampled) s.simulation.sample_time_s = 0.05;
    s.simulation.max_speed = 0.5;  // the robots reach about 1 m/s in paper-exp1
    const SimulationResult r = simulate(s);
    EXPECT_EQ(r.status, SimulationStatus::kDiverged) << sampled;
    EXPECT_THAT(r.message, HasSubstr("diverged at t = "));
    EXPECT_THAT(r.message, HasSubstr("> simulation.divergence.max_speed = 0.5"));
    EXPECT_GT(r.failure_time_s, 0.0);
    EXPECT_LT(r.failure_time_s, s.simulation.duration_s);
    EXPECT_STREQ(status_name(r.status), "diverged");
  }
}

TEST(Divergence, TheDefaultBoundsLeaveThePaperRunsAlone) {
  for (const char* preset : {"paper-exp1", "paper-exp2"})
    for (const char* c : {"pd", "pd-di", "pd-smcv", "smc", "smc-smcv", "smc-di"}) {
      const SimulationResult r = simulate(load_scenario(preset, std::string(c)));
      EXPECT_TRUE(r.ok()) << preset << " " << c << ": " << r.message;
    }
}

TEST(Bounds, SampleCountsAreCheckedBeforeAnyWork) {
  Scenario s = load_scenario("paper-exp1");
  s.simulation.sample_time_s = 1e-300;  // once an overflow: zero samples, every ISE 0
  EXPECT_THAT(s.validate(), HasSubstr("more than the limit of 1e+07"));
  EXPECT_THROW(simulate(s), InputError);
  s.simulation.sample_time_s = 0.05;
  s.simulation.duration_s = 1e9;
  EXPECT_THROW(simulate(s), InputError);
  Scenario c = load_scenario("paper-exp1");
  SimulateOptions options;
  options.record_trace = true;
  options.trace_interval_s = 1e-9;
  EXPECT_THAT(trace_size_problem(c, options), HasSubstr("more than the limit"));
  EXPECT_THROW(simulate(c, options), InputError);
  options.trace_interval_s = std::nan("");
  EXPECT_THROW(simulate(c, options), InputError);
}

}  // namespace
}  // namespace formtune
