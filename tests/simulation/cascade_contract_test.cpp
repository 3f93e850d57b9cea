// The contract every cascade keeps in both modes, checked by one
// parameterised test over kCascadeNames × {continuous, sampled}:
//
//   (a) the exact gradient (simulate_sensitivities, simulation/sensitivity.hpp)
//       agrees with central finite differences of simulate()'s metrics for
//       every gain the cascade reads (cascade_uses_gain);
//   (b) the controller's step allocates nothing after construction
//       (SampledController::step in both modes, step_continuous in
//       continuous mode, SampledPlant::advance in sampled mode);
//   (c) the same numbers as the simulator: in sampled mode SampledController
//       + SampledPlant driven by hand give simulate()'s metrics bit for bit;
//       in continuous mode the continuous control step on a trace row's
//       state gives the row's command bit for bit; in both modes the
//       sensitivity pass's own run (the primal values it reports with the
//       gradient) agrees with simulate() to the tolerance documented below.
//
// The scenario: paper-exp2 shortened to 6 s with its disturbance (x1.5) at
// 3.05 s, inside a sample interval in sampled mode (Ts = 0.1 s), and the
// *-smcv switch widened to 0.5 so that the sampled loops do not chatter
// (docs/model.md §5.6; a chattering discrete loop has no smooth cost). No
// saturation: the binding clamp and its once-differentiable cost are
// sensitivity_test's, anti-windup and robot.delay have their own tests.
//
// This binary replaces the global operator new (allocation_counter.hpp,
// included first so that every use in this file sees the replacement).
// GCC 12 inlines the replaced operator delete (free) into GoogleTest's
// factories but not the replaced operator new (malloc), and then warns that
// free is given what operator new returned: a false -Wmismatched-new-delete.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "allocation_counter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "formtune/controllers/cascade.hpp"
#include "formtune/controllers/sampled_controller.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/continuous_control.hpp"
#include "formtune/simulation/sampled_plant.hpp"
#include "formtune/simulation/sensitivity.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune {
namespace {

constexpr double kSampleTime = 0.1;

struct Case {
  std::string cascade;
  bool sampled;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.cascade << (c.sampled ? " sampled" : " continuous");
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string n = info.param.cascade + (info.param.sampled ? "_sampled" : "_continuous");
  for (char& c : n)
    if (c == '-') c = '_';
  return n;
}

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (const auto name : kCascadeNames)
    for (const bool sampled : {false, true}) cases.push_back({std::string(name), sampled});
  return cases;
}

Scenario contract_scenario(const Case& c) {
  Scenario s = load_scenario("paper-exp2", c.cascade);
  s.simulation.duration_s = 6.0;
  s.disturbance->time_s = 3.05;
  s.disturbance->factor = Phi::Constant(1.5);
  s.controller.gains.switch_width = Vec2::Constant(0.5);
  if (c.sampled) s.simulation.sample_time_s = kSampleTime;
  return s;
}

/// Every numeric gain the cascade reads, all its components moved together.
std::vector<GainParameter> gains_used(CascadeKind kind) {
  std::vector<GainParameter> p;
  for (const GainInfo& info : kGainInfo)
    if (cascade_uses_gain(kind, info.name)) p.push_back({std::string(info.name), -1});
  return p;
}

/// The scenario with every component of gain `name` moved by dv.
Scenario moved(Scenario s, const std::string& name, double dv) {
  const GainRef ref = gain_by_name(s.controller.gains, name);
  for (int k = 0; k < ref.size; ++k) ref.data[k] += dv;
  return s;
}

class CascadeModeContract : public ::testing::TestWithParam<Case> {};

// (a) The gradient against central differences of simulate() run at 1000x
// tighter tolerances, step h = 1e-4 v (v the gain's first component), for
// sum(ISE) and for the effort. The tolerance, max(1e-4 |D|, 1e-6 M / v) for
// a difference D of a metric M:
//  - truncation: the central difference is off by h^2 f'''/6, relative
//    (h/v)^2 = 1e-8 for a metric that varies on the gain's own scale;
//  - rounding and integrator noise: at the tightened tolerances the metrics
//    carry ~1e-11 relative error (docs/model.md §8), so the difference
//    carries ~eps_M M / h = 1e-11 M / (1e-4 v) = 1e-7 M / v: for a gain
//    that hardly moves the metric (elasticity v dM/dv below 1e-3) that is
//    more than 1e-4 of the difference, hence the absolute floor 1e-6 M / v
//    (10x the estimate);
//  - the derivative itself is computed at the scenario's tolerance (rtol
//    1e-8, sensitivities under error control in continuous mode, exact AD
//    of the discrete map in sampled mode): ~1e-8 relative.
// 1e-4 relative is 100x the larger of truncation and derivative error; a
// wrong term (a missing Udot_c sensitivity, sensitivities lost at the
// disturbance restart, a gain seeded into the wrong law) is off by far more.
TEST_P(CascadeModeContract, GradientMatchesCentralDifferencesForEveryGainItReads) {
  const Scenario s = contract_scenario(GetParam());
  const std::vector<GainParameter> params = gains_used(s.controller.kind);
  ASSERT_FALSE(params.empty());
  const MetricSensitivities m = simulate_sensitivities(s, params);
  ASSERT_TRUE(m.run.ok()) << m.run.message;
  Scenario tight = s;
  tight.simulation.rtol *= 1e-3;
  tight.simulation.atol *= 1e-3;
  for (std::size_t i = 0; i < params.size(); ++i) {
    const std::string& name = params[i].gain;
    SCOPED_TRACE(name);
    const double v = std::abs(gain_by_name(s.controller.gains, name)[0]);
    const double h = 1e-4 * v;
    const SimulationResult plus = simulate(moved(tight, name, h));
    const SimulationResult minus = simulate(moved(tight, name, -h));
    ASSERT_TRUE(plus.ok() && minus.ok()) << plus.message << minus.message;
    const double fd_ise = (plus.metrics.ise.sum() - minus.metrics.ise.sum()) / (2.0 * h);
    const double fd_effort = (plus.metrics.effort - minus.metrics.effort) / (2.0 * h);
    const double ise = 0.5 * (plus.metrics.ise.sum() + minus.metrics.ise.sum());
    const double effort = 0.5 * (plus.metrics.effort + minus.metrics.effort);
    const auto col = static_cast<Eigen::Index>(i);
    EXPECT_NEAR(m.ise.col(col).sum(), fd_ise, std::max(1e-4 * std::abs(fd_ise), 1e-6 * ise / v));
    EXPECT_NEAR(m.effort(col), fd_effort, std::max(1e-4 * std::abs(fd_effort), 1e-6 * effort / v));
  }
}

// (b) and (c), sampled mode: the loop of sampled_plant.hpp by hand. Nothing
// is allocated between the first step and the last advance (the disturbance
// split included), and the metrics, robots and step counts are simulate()'s
// bit for bit (it runs this same loop).
TEST_P(CascadeModeContract, TheStepAllocatesNothingAndTheLoopIsTheSimulators) {
  const Scenario s = contract_scenario(GetParam());
  const SimulationResult reference = simulate(s);
  ASSERT_TRUE(reference.ok()) << reference.message;
  const CascadeConfig config = cascade_config(s);
  const double T = s.simulation.duration_s;
  if (!GetParam().sampled) {
    // Continuous mode: the simulator's control step (step_continuous) on the
    // state of every trace row gives that row's command bit for bit, and
    // neither it nor a SampledController stepped on the same states
    // allocates.
    SimulateOptions traced;
    traced.record_trace = true;
    traced.trace_interval_s = kSampleTime;
    const SimulationResult r = simulate(s, traced);
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_GT(r.trace.size(), 50u);
    const CascadeController cascade(config);
    SampledController controller(config, kSampleTime);
    std::vector<Vec6> continuous_U(r.trace.size()), sampled_U(r.trace.size());
    ControlOutput out;
    bool sampled_ok = true;
    const long before = testing::allocations();
    for (std::size_t k = 0; k < r.trace.size(); ++k) {
      const TraceSample& row = r.trace[k];
      const ReferenceSample ref = evaluate_reference(s.reference, row.t_s);
      step_continuous(cascade, formation_state(row.robots), row.z_F, row.z_V, ref, out);
      continuous_U[k] = out.U_ref;
      sampled_U[k] = controller.step(row.t_s, row.robots, ref).U_ref;
      sampled_ok = sampled_ok && controller.ok();
    }
    EXPECT_EQ(testing::allocations() - before, 0);
    EXPECT_TRUE(sampled_ok) << controller.failure_reason();
    for (std::size_t k = 0; k < r.trace.size(); ++k) {
      EXPECT_EQ(continuous_U[k], r.trace[k].U_ref) << "t = " << r.trace[k].t_s;
      EXPECT_TRUE(sampled_U[k].allFinite()) << "t = " << r.trace[k].t_s;
    }
    return;
  }
  const long N = std::lround(T / kSampleTime);
  SampledPlant plant(s);
  SampledController controller(config, kSampleTime);
  std::vector<RobotState> robots(3);  // read_robots fills it without allocating
  auto robots_now = [&]() -> const std::vector<RobotState>& {
    plant.read_robots(robots);
    return robots;
  };
  long k = 0;
  const long before = testing::allocations();
  for (; k < N; ++k) {
    const double t_k = k * kSampleTime;
    const ControlOutput& out =
        controller.step(t_k, robots_now(), evaluate_reference(s.reference, t_k));
    if (!controller.ok() ||
        plant.advance(out.U_ref, k == N - 1 ? T : (k + 1) * kSampleTime) != SimulationStatus::kOk)
      break;
  }
  EXPECT_EQ(testing::allocations() - before, 0);
  ASSERT_EQ(k, N) << controller.failure_reason() << plant.message();
  EXPECT_EQ(plant.time_s(), T);
  const Metrics m = plant.metrics();
  EXPECT_EQ(m.ise, reference.metrics.ise);
  EXPECT_EQ(m.iae, reference.metrics.iae);
  EXPECT_EQ(m.itae, reference.metrics.itae);
  EXPECT_EQ(m.effort, reference.metrics.effort);
  EXPECT_EQ(plant.robots(), reference.final_robots);
  EXPECT_EQ(plant.steps(), reference.steps);
  EXPECT_EQ(plant.restarts(), reference.restarts);
}

// (c) The run simulate_sensitivities reports with the gradient is
// simulate()'s run, but it is not the same computation, so not the same
// bits:
//  - sampled: the controller and the plant run on Jets, every step size and
//    accept decision read from the values, so the samples, the split at the
//    disturbance, the steps and the right-hand-side calls are the same
//    (EXPECT_EQ), and the values differ only where ceres::Jet's division
//    rounds differently (a / b as a * (1 / b)): a few ulps per operation,
//    1e-10 relative over the run;
//  - continuous: CVODES integrates the state with its sensitivities and
//    puts both under error control, so it takes other steps than
//    simulate(): the metrics agree to the integration's accuracy, 1e-5
//    relative (docs/model.md §8 at rtol 1e-8); IAE and ITAE are not
//    integrated by the sensitivity pass, so only ISE and effort compare.
TEST_P(CascadeModeContract, TheSensitivityRunIsTheSimulation) {
  const Scenario s = contract_scenario(GetParam());
  const SimulationResult r = simulate(s);
  const MetricSensitivities m = simulate_sensitivities(s, gains_used(s.controller.kind));
  ASSERT_TRUE(r.ok() && m.run.ok()) << r.message << m.run.message;
  EXPECT_EQ(m.run.final_time_s, r.final_time_s);
  EXPECT_EQ(m.run.restarts, r.restarts);
  if (GetParam().sampled) {
    EXPECT_EQ(m.run.steps, r.steps);
    EXPECT_EQ(m.run.rhs_evaluations, r.rhs_evaluations);
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR(m.run.metrics.ise(j), r.metrics.ise(j), 1e-10 * r.metrics.ise(j)) << j;
      EXPECT_NEAR(m.run.metrics.iae(j), r.metrics.iae(j), 1e-10 * r.metrics.iae(j)) << j;
    }
    EXPECT_NEAR(m.run.metrics.effort, r.metrics.effort, 1e-10 * r.metrics.effort);
  } else {
    for (int j = 0; j < 6; ++j)
      EXPECT_NEAR(m.run.metrics.ise(j), r.metrics.ise(j), 1e-5 * r.metrics.ise(j) + 1e-12) << j;
    EXPECT_NEAR(m.run.metrics.effort, r.metrics.effort, 1e-5 * r.metrics.effort);
  }
}

INSTANTIATE_TEST_SUITE_P(EveryCascadeAndMode, CascadeModeContract, ::testing::ValuesIn(all_cases()),
                         case_name);

TEST(CascadeModeContractCounter, SeesAllocations) {
  const long before = testing::allocations();
  std::vector<double>* volatile p = new std::vector<double>(10);  // volatile: not elided
  delete p;
  EXPECT_GE(testing::allocations() - before, 2);
}

}  // namespace
}  // namespace formtune
