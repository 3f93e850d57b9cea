// robot.delay (docs/model.md §5.2): a command computed at t_k reaches the
// plant at t_k + delay. A dead time of whole samples is the simulator run with
// the commands shifted by that many samples (zero before the first arrives),
// bit for bit; a dead time inside a sample splits the intervals and goes to the
// undelayed run as it shrinks; continuous mode and negative values are refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <deque>

#include "formtune/controllers/sampled_controller.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/simulation/sampled_plant.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune {
namespace {

Scenario sampled_exp1(double Ts, double duration_s) {
  Scenario s = load_scenario("paper-exp1");
  s.simulation.sample_time_s = Ts;
  s.simulation.duration_s = duration_s;
  return s;
}

TEST(CommandDelay, WholeSamplesAreTheShiftedCommandRun) {
  // 5 s: at the paper's gains the loop with a 3-sample dead time is
  // unstable and passes the divergence bound (docs/model.md §5.4) at 8.4 s.
  const Scenario undelayed = sampled_exp1(0.1, 5.0);
  Scenario s = undelayed;
  s.robot.delay_s = 0.3;  // 3 samples
  const SimulationResult delayed = simulate(s);
  ASSERT_TRUE(delayed.ok()) << delayed.message;
  // By hand: the controller sees the plant, the plant gets U_{k-3} (0 before).
  SampledPlant plant(undelayed);
  SampledController controller(cascade_config(undelayed), 0.1);
  std::deque<Vec6> pipe(3, Vec6::Zero());
  const long N = 50;
  for (long k = 0; k < N; ++k) {
    const double t_k = k * 0.1;
    pipe.push_back(
        controller.step(t_k, plant.robots(), evaluate_reference(undelayed.reference, t_k)).U_ref);
    ASSERT_EQ(plant.advance(pipe.front(), k == N - 1 ? 5.0 : (k + 1) * 0.1), SimulationStatus::kOk);
    pipe.pop_front();
  }
  EXPECT_EQ(plant.metrics().ise, delayed.metrics.ise);
  EXPECT_EQ(plant.metrics().effort, delayed.metrics.effort);
  EXPECT_EQ(plant.robots(), delayed.final_robots);
  // And the dead time matters: the undelayed run differs.
  const SimulationResult plain = simulate(undelayed);
  EXPECT_GT((plain.metrics.ise - delayed.metrics.ise).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(CommandDelay, ADelayInsideASampleSplitsTheIntervalAndVanishesContinuously) {
  // pd, whose sampled loop does not chatter at Ts = 0.1 (the *-smcv loops do,
  // docs/model.md §8, and amplify any perturbation from sample to sample).
  Scenario undelayed = sampled_exp1(0.1, 10.0);
  undelayed.controller.kind = CascadeKind{OuterLaw::kPd, InnerLaw::kNone};
  const SimulationResult plain = simulate(undelayed);
  Scenario s = undelayed;
  s.robot.delay_s = 0.05;
  const SimulationResult half = simulate(s);
  ASSERT_TRUE(half.ok()) << half.message;
  EXPECT_EQ(half.restarts, 2 * plain.restarts);  // every interval split once at t_k + 0.05
  // ISE is continuous in the dead time: 1 us of delay moves it by ~1e-5 relative
  // at most (the commands act 1e-5 of a sample later).
  s.robot.delay_s = 1e-6;
  const SimulationResult tiny = simulate(s);
  for (int j = 0; j < 6; ++j)
    EXPECT_NEAR(tiny.metrics.ise[j], plain.metrics.ise[j],
                1e-4 * std::abs(plain.metrics.ise[j]) + 1e-12)
        << j;
}

TEST(CommandDelay, ContinuousModeAndNegativeDelaysAreRefused) {
  Scenario s = load_scenario("paper-exp1");
  s.robot.delay_s = 0.1;
  EXPECT_THAT(s.validate(),
              ::testing::HasSubstr("robot.delay: a command dead time needs sampled mode"));
  EXPECT_THROW(simulate(s), InputError);
  s.simulation.sample_time_s = 0.1;
  EXPECT_EQ(s.validate(), "");
  s.robot.delay_s = -0.1;
  EXPECT_THAT(s.validate(), ::testing::HasSubstr("robot.delay"));
}

}  // namespace
}  // namespace formtune
