// SampledPlant (docs/model.md §5.2–§5.3): stepping it with SampledController
// sample by sample reproduces simulate() bit for bit (it is the same code),
// a disturbance splits an interval, an interval can be split by the caller
// at the integrator's tolerance, bad calls are refused, failures latch.
#include <gtest/gtest.h>

#include <cmath>

#include "formtune/controllers/sampled_controller.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/simulation/sampled_plant.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune {
namespace {

/// Controller step, plant advance, repeat: the loop of sampled_plant.hpp.
Metrics run_loop(const Scenario& s, SampledPlant& plant) {
  const double Ts = *s.simulation.sample_time_s, T = s.simulation.duration_s;
  const long N = std::lround(T / Ts);
  SampledController controller(cascade_config(s), Ts);
  for (long k = 0; k < N; ++k) {
    const double t_k = k * Ts;
    const ControlOutput& out =
        controller.step(t_k, plant.robots(), evaluate_reference(s.reference, t_k));
    EXPECT_TRUE(controller.ok()) << controller.failure_reason();
    EXPECT_EQ(plant.advance(out.U_ref, k == N - 1 ? T : (k + 1) * Ts), SimulationStatus::kOk)
        << plant.message();
  }
  return plant.metrics();
}

class SampledPlantTest : public ::testing::TestWithParam<std::string_view> {};

TEST_P(SampledPlantTest, SteppedByHandItIsTheSimulatorsSampledMode) {
  // paper-exp2 at Ts = 0.1 with the disturbance inside an interval (50.05 s).
  Scenario s = load_scenario("paper-exp2", std::string(GetParam()));
  s.simulation.sample_time_s = 0.1;
  s.disturbance->time_s = 50.05;
  const SimulationResult reference = simulate(s);
  ASSERT_TRUE(reference.ok()) << reference.message;
  SampledPlant plant(s);
  const Metrics m = run_loop(s, plant);
  EXPECT_EQ(m.ise, reference.metrics.ise);
  EXPECT_EQ(m.iae, reference.metrics.iae);
  EXPECT_EQ(m.itae, reference.metrics.itae);
  EXPECT_EQ(m.effort, reference.metrics.effort);
  EXPECT_EQ(plant.robots(), reference.final_robots);
  EXPECT_EQ(plant.steps(), reference.steps);
  EXPECT_EQ(plant.restarts(), reference.restarts);
  EXPECT_EQ(plant.restarts(), 1000 + 1);  // one per sample, one more at the split
  EXPECT_EQ(plant.plant_phi(), s.disturbance->factor.cwiseProduct(s.robot.phi));
  // reset() is a fresh plant.
  plant.reset();
  EXPECT_EQ(plant.time_s(), 0.0);
  EXPECT_EQ(plant.robots(), s.initial);
  EXPECT_EQ(plant.metrics().ise, Vec6::Zero());
  EXPECT_EQ(plant.plant_phi(), s.robot.phi);
  EXPECT_EQ(run_loop(s, plant).ise, reference.metrics.ise);
}

INSTANTIATE_TEST_SUITE_P(AllCascades, SampledPlantTest, ::testing::ValuesIn(kCascadeNames),
                         [](const auto& info) {
                           std::string n(info.param);
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

TEST(SampledPlantTest2, AnIntervalSplitByTheCallerAgreesToTheTolerance) {
  // Advancing 0 → 0.05 → 0.1 under the same held command only adds a
  // restart: the state agrees with one advance to a little above the
  // integrator's error control (rtol 1e-8 on states of size ~10).
  Scenario s = load_scenario("paper-exp1");
  s.simulation.sample_time_s = 0.1;
  SampledPlant once(s), twice(s);
  const Vec6 U_ref = (Vec6() << 0.3, 0.1, 0.2, -0.2, 0.25, 0.05).finished();
  ASSERT_EQ(once.advance(U_ref, 1.0), SimulationStatus::kOk);
  ASSERT_EQ(twice.advance(U_ref, 0.5), SimulationStatus::kOk);
  ASSERT_EQ(twice.advance(U_ref, 1.0), SimulationStatus::kOk);
  EXPECT_EQ(twice.restarts(), once.restarts() + 1);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 5; ++k)
      EXPECT_NEAR(twice.robots()[i](k), once.robots()[i](k),
                  1e-7 * (1 + std::abs(once.robots()[i](k))));
  EXPECT_NEAR(twice.metrics().effort, once.metrics().effort, 1e-7 * once.metrics().effort);
  // The effort integral of a held command is |U_ref|^2 t exactly.
  EXPECT_NEAR(once.metrics().effort, U_ref.squaredNorm() * 1.0, 1e-12);
}

TEST(SampledPlantTest2, RefusesBadCallsAndLatchesFailures) {
  Scenario s = load_scenario("paper-exp1");
  SampledPlant plant(s);  // a continuous scenario is a plant too
  const Vec6 zero = Vec6::Zero();
  EXPECT_THROW(plant.advance(zero, 0.0), InputError);
  EXPECT_THROW(plant.advance(zero, std::nan("")), InputError);
  ASSERT_EQ(plant.advance(zero, 0.5), SimulationStatus::kOk);
  EXPECT_THROW(plant.advance(zero, 0.5), InputError);
  Vec6 bad = zero;
  bad(3) = INFINITY;
  EXPECT_EQ(plant.advance(bad, 1.0), SimulationStatus::kNonFinite);
  EXPECT_EQ(plant.message(), "t = 0.5 s: non-finite command");
  EXPECT_EQ(plant.advance(zero, 1.0), SimulationStatus::kNonFinite);  // latched
  EXPECT_EQ(plant.time_s(), 0.5);
  plant.reset();
  EXPECT_TRUE(plant.ok());
  EXPECT_EQ(plant.advance(zero, 1.0), SimulationStatus::kOk);
  Scenario invalid = s;
  invalid.robot.a_m = 0.0;
  EXPECT_THROW(SampledPlant{invalid}, InputError);
}

TEST(SampledPlantTest2, TheStepBudgetEndsAnAdvanceAsTooMuchWork) {
  Scenario s = load_scenario("paper-exp1");
  SampledPlantOptions options;
  options.max_steps = 3;
  SampledPlant plant(s, options);
  const Vec6 U_ref = Vec6::Constant(0.2);
  EXPECT_EQ(plant.advance(U_ref, 30.0), SimulationStatus::kIntegratorFailure);
  EXPECT_NE(plant.message().find("too much work"), std::string::npos) << plant.message();
}

}  // namespace
}  // namespace formtune
