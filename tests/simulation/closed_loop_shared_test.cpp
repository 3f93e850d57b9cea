// The pieces of the closed loop that the simulator, SampledPlant and the
// gradient's passes share (src/simulation/detail/): the disturbance schedule
// of docs/model.md §5.3 and the state layout of §5.1–§5.2, on double and on
// the gradient's Jets.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/simulation/detail/disturbance_schedule.hpp"
#include "formtune/simulation/sampled_plant.hpp"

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

}  // namespace
}  // namespace formtune
