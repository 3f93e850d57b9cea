// The pieces of the closed loop that the simulator, SampledPlant and the
// gradient's passes share (src/simulation/detail/): the disturbance schedule
// of docs/model.md §5.3, the state layout of §5.1–§5.2, the sampled plant of
// §5.2 on double and on the gradient's Jets, and the continuous mode's
// segment driver (§5.1, §5.4).
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <string>

#include "formtune/controllers/sampled_controller.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/simulation/detail/disturbance_schedule.hpp"
#include "formtune/simulation/detail/plant_between_samples.hpp"
#include "formtune/simulation/sampled_plant.hpp"
#include "formtune/simulation/sensitivity.hpp"

namespace formtune {
namespace {

TEST(DisturbanceScheduleTest, ThePlantSwitchesOnceInsideTheRunAndTheModelNever) {
  Scenario s = load_scenario("paper-exp2", std::string("pd-smcv"));
  s.disturbance->factor << 1.5, 2.0, 0.5, 1.0, 3.0, 0.25;
  const Phi disturbed = s.disturbance->factor.cwiseProduct(s.robot.phi);
  s.robot.phi_model = s.robot.phi * 1.1;  // a model error the schedule must keep apart
  {
    const detail::DisturbanceSchedule inside(s);
    ASSERT_TRUE(inside.switch_time.has_value());
    EXPECT_EQ(*inside.switch_time, s.disturbance->time_s);
    EXPECT_EQ(inside.plant_phi_before, s.robot.phi);
    EXPECT_EQ(inside.plant_phi_after, disturbed);
    EXPECT_EQ(inside.controller_phi, s.robot.phi_model);
    EXPECT_EQ(inside.controller_phi, cascade_config(s).phi_model);
  }
  {
    s.disturbance->time_s = 0.0;  // disturbed from the start: nothing switches
    const detail::DisturbanceSchedule at_start(s);
    EXPECT_FALSE(at_start.switch_time.has_value());
    EXPECT_EQ(at_start.plant_phi_before, disturbed);
    EXPECT_EQ(at_start.plant_phi_after, disturbed);
    EXPECT_EQ(at_start.controller_phi, s.robot.phi_model);
  }
  {
    s.disturbance.reset();
    const detail::DisturbanceSchedule none(s);
    EXPECT_FALSE(none.switch_time.has_value());
    EXPECT_EQ(none.plant_phi_before, s.robot.phi);
    EXPECT_EQ(none.plant_phi_after, s.robot.phi);
  }
}

TEST(DisturbanceScheduleTest, SampledPlantFollowsIt) {
  Scenario s = load_scenario("paper-exp2", std::string("pd"));
  s.simulation.sample_time_s = 0.1;
  s.simulation.duration_s = 1.0;
  s.disturbance->time_s = 0.45;  // inside the fifth interval: it splits it
  const detail::DisturbanceSchedule schedule(s);
  SampledPlant plant(s);
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(plant.plant_phi(),
              plant.time_s() < 0.45 ? schedule.plant_phi_before : schedule.plant_phi_after)
        << k;
    ASSERT_EQ(plant.advance(Vec6::Constant(0.1), 0.1 * (k + 1)), SimulationStatus::kOk);
  }
  EXPECT_EQ(plant.plant_phi(), schedule.plant_phi_after);
  EXPECT_EQ(plant.restarts(), 10 + 1);
}

TEST(UnpackRobotsTest, OneLayoutOnDoubleAndOnJets) {
  double y[detail::kLoopStates];
  for (int k = 0; k < detail::kLoopStates; ++k) y[k] = 1.0 + k;
  using J = ceres::Jet<double, 2>;
  J yj[detail::kLoopStates];
  for (int k = 0; k < detail::kLoopStates; ++k) yj[k] = J(y[k], k % 2);
  const FormationState x = detail::unpack_robots(y);
  const FormationStateT<J> xj = detail::unpack_robots(yj);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(x.h(2 * i), y[5 * i]);
    EXPECT_EQ(x.h(2 * i + 1), y[5 * i + 1]);
    EXPECT_EQ(x.psi(i), y[5 * i + 2]);
    EXPECT_EQ(x.U(2 * i), y[5 * i + 3]);
    EXPECT_EQ(x.U(2 * i + 1), y[5 * i + 4]);
  }
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(xj.h(k).a, x.h(k));
    EXPECT_EQ(xj.U(k).a, x.U(k));
    EXPECT_EQ(xj.U(k).v, yj[5 * (k / 2) + 3 + k % 2].v);  // the dual parts come along
  }
  for (int i = 0; i < 3; ++i) EXPECT_EQ(xj.psi(i).a, x.psi(i));
}

/// paper-exp2 at Ts = 0.1 for 6 s, the disturbance inside an interval (3.05 s).
Scenario sampled_scenario(const char* cascade) {
  Scenario s = load_scenario("paper-exp2", std::string(cascade));
  s.simulation.sample_time_s = 0.1;
  s.simulation.duration_s = 6.0;
  s.disturbance->time_s = 3.05;
  s.disturbance->factor = Phi::Constant(1.5);
  return s;
}

class PlantBetweenSamplesTest : public ::testing::TestWithParam<double> {};

TEST_P(PlantBetweenSamplesTest, OnJetsItTakesTheStepsItTakesOnDouble) {
  // The gradient's sampled pass runs the plant on Jets: every step size and
  // accept decision reads the values, so under the same held commands it
  // takes the double plant's steps, and its values stay with the double
  // ones (they differ only where Ceres rounds a division differently, by
  // the inverse). With robot.delay (GetParam) the commands in flight too.
  Scenario s = sampled_scenario("pd-smcv");
  s.robot.delay_s = GetParam();
  using J = ceres::Jet<double, 3>;
  detail::PlantBetweenSamples<double> plant(s, nullptr, 0);
  detail::PlantBetweenSamples<J> jet_plant(s, nullptr, 0);
  SampledController controller(cascade_config(s), 0.1);
  for (int k = 0; k < 60; ++k) {
    const double t_k = 0.1 * k;
    std::array<RobotState, 3> robots;
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 5; ++c) robots[i](c) = plant.y()[5 * i + c];
    const ControlOutput& out = controller.step(t_k, robots, evaluate_reference(s.reference, t_k));
    ASSERT_TRUE(controller.ok()) << controller.failure_reason();
    const Vec6T<J> U = out.U_ref.cast<J>();
    ASSERT_EQ(plant.advance(out.U_ref, k == 59 ? 6.0 : 0.1 * (k + 1)), SimulationStatus::kOk);
    ASSERT_EQ(jet_plant.advance(U, k == 59 ? 6.0 : 0.1 * (k + 1)), SimulationStatus::kOk);
  }
  EXPECT_EQ(jet_plant.steps(), plant.steps());
  EXPECT_EQ(jet_plant.rhs_evaluations(), plant.rhs_evaluations());
  EXPECT_EQ(jet_plant.restarts(), plant.restarts());
  EXPECT_EQ(jet_plant.restarts(), 60 + 1 + (GetParam() > 0.0 ? 60 : 0));  // + the split
  EXPECT_EQ(jet_plant.t(), plant.t());
  EXPECT_EQ(jet_plant.plant_phi(), plant.plant_phi());
  for (int k = 0; k < detail::kSampledStates; ++k) {
    EXPECT_NEAR(jet_plant.y()[k].a, plant.y()[k], 1e-10 * (1.0 + std::abs(plant.y()[k]))) << k;
    EXPECT_EQ(jet_plant.y()[k].v, Eigen::Vector3d::Zero().eval()) << k;  // no direction seeded
  }
  const Metrics m = plant.metrics(), mj = jet_plant.metrics();
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(mj.ise(j), m.ise(j), 1e-10 * m.ise(j)) << j;
    EXPECT_NEAR(mj.iae(j), m.iae(j), 1e-10 * m.iae(j)) << j;
    EXPECT_NEAR(mj.itae(j), m.itae(j), 1e-10 * m.itae(j)) << j;
  }
  EXPECT_NEAR(mj.effort, m.effort, 1e-10 * m.effort);
}

INSTANTIATE_TEST_SUITE_P(WithAndWithoutDelay, PlantBetweenSamplesTest,
                         ::testing::Values(0.0, 0.03));

// The gradient's sampled run against simulate()'s sampled run (the same
// samples, split, steps and metrics to rounding) is checked for every cascade
// by cascade_contract_test.cpp (TheSensitivityRunIsTheSimulation).

/// The reason of a failure message, after "t = <t> s: " (docs/model.md §5.4).
std::string reason_of(const std::string& message) {
  const std::size_t colon = message.find("s: ");
  return colon == std::string::npos ? message : message.substr(colon + 3);
}

TEST(ContinuousSegmentsTest, TheGradientsContinuousRunHasTheSimulatorsSegmentsAndEndings) {
  // simulate() and simulate_sensitivities() run one driver
  // (continuous_segments.hpp): the same restart at the disturbance, and the
  // same status and wording when a run ends early, whatever ends it.
  Scenario s = load_scenario("paper-exp2", std::string("pd-smcv"));
  s.simulation.duration_s = 4.0;
  s.disturbance->time_s = 2.0;
  {
    const SimulationResult r = simulate(s);
    const MetricSensitivities m = simulate_sensitivities(s, {{"k1", -1}});
    ASSERT_TRUE(r.ok() && m.run.ok()) << r.message << m.run.message;
    EXPECT_EQ(r.restarts, 2);
    EXPECT_EQ(m.run.restarts, r.restarts);
    EXPECT_EQ(m.run.final_time_s, r.final_time_s);
  }
  {
    // The step budget, summed over the segments.
    SimulateOptions budget;
    budget.max_steps = 40;
    const SimulationResult r = simulate(s, budget);
    const MetricSensitivities m = simulate_sensitivities(s, {{"k1", -1}}, budget);
    EXPECT_EQ(r.status, SimulationStatus::kIntegratorFailure);
    EXPECT_EQ(m.run.status, r.status);
    EXPECT_EQ(r.steps, 40);
    EXPECT_EQ(m.run.steps, r.steps);
    EXPECT_EQ(reason_of(r.message),
              "too much work: more than 40 integrator steps "
              "(SimulateOptions::max_steps)");
    EXPECT_EQ(reason_of(m.run.message), reason_of(r.message));
  }
  {
    // The caller's stop flag, raised before the run.
    const std::atomic<bool> stop{true};
    SimulateOptions stopped;
    stopped.stop = &stop;
    const SimulationResult r = simulate(s, stopped);
    const MetricSensitivities m = simulate_sensitivities(s, {{"k1", -1}}, stopped);
    EXPECT_EQ(r.status, SimulationStatus::kInterrupted);
    EXPECT_EQ(m.run.status, r.status);
    EXPECT_EQ(r.message, "t = 0 s: interrupted");
    EXPECT_EQ(m.run.message, r.message);
  }
  {
    // The loop's own failure: robots on a line at the start (docs/model.md §2.5).
    Scenario collinear = s;
    collinear.initial[1].head<2>() = 0.5 * (s.initial[0].head<2>() + s.initial[2].head<2>());
    const SimulationResult r = simulate(collinear);
    const MetricSensitivities m = simulate_sensitivities(collinear, {{"k1", -1}});
    EXPECT_EQ(r.status, SimulationStatus::kDegenerateFormation) << r.message;
    EXPECT_EQ(m.run.status, r.status);
    EXPECT_EQ(m.run.message, r.message);
  }
}

}  // namespace
}  // namespace formtune
