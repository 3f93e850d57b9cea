// SampledController (docs/model.md §5.2) against the simulator's sampled mode:
// the U_ref sequence of a run equals, bit for bit, both a reimplementation of
// the discrete laws written here from the CascadeController primitives and
// the object fed the run's own robot states; reset() gives a fresh run; a
// degenerate formation latches a zero command.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "formtune/controllers/sampled_controller.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune {
namespace {

/// The paper-exp1 start in sampled mode with saturation, for every cascade.
Scenario sampled_scenario(std::string_view cascade) {
  Scenario s = load_scenario("paper-exp1", std::string(cascade));
  s.simulation.duration_s = 20.0;
  s.simulation.sample_time_s = 0.1;
  s.robot.saturation = Saturation{0.75, 1.745};
  return s;
}

class SampledControllerTest : public ::testing::TestWithParam<std::string_view> {};

TEST_P(SampledControllerTest, ReproducesTheSimulatorsCommandsExactly) {
  const Scenario s = sampled_scenario(GetParam());
  SimulateOptions options;
  options.record_trace = true;
  const SimulationResult run = simulate(s, options);
  ASSERT_TRUE(run.ok()) << run.message;
  const double Ts = *s.simulation.sample_time_s;
  const long N = std::lround(s.simulation.duration_s / Ts);
  ASSERT_EQ(static_cast<long>(run.trace.size()), N + 1);  // + the final row

  // The discrete laws of docs/model.md §5.2, written out here.
  const CascadeController cascade(cascade_config(s));
  Vec6 z_F = Vec6::Zero(), z_V = Vec6::Zero(), U_c_previous = Vec6::Zero();
  SampledController controller(cascade_config(s), Ts);
  for (long k = 0; k < N; ++k) {
    const TraceSample& row = run.trace[k];
    const double t_k = k * Ts;
    ASSERT_EQ(row.t_s, t_k);
    const ReferenceSample ref = evaluate_reference(s.reference, t_k);
    const FormationState x = formation_state(row.robots);
    Vec6 e = ref.q_d - formation_q<double>(x.h);
    e(kTheta) = wrap_angle(e(kTheta));
    z_F += Ts * e;
    ControlOutput expected;
    cascade.outer_double(x, z_F, ref, expected);
    ASSERT_EQ(expected.degeneracy, FormationDegeneracy::kNone);
    const Vec6 Udot_c = k == 0 ? Vec6::Zero() : Vec6((expected.U_c - U_c_previous) / Ts);
    U_c_previous = expected.U_c;
    z_V += Ts * (expected.U_c - x.U);
    const Vec6 U_ref = cascade.inner(expected.U_c, Udot_c, x.U, z_V);

    const ControlOutput& got = controller.step(t_k, row.robots, ref);
    ASSERT_TRUE(controller.ok()) << controller.failure_reason();
    EXPECT_EQ(got.U_ref, U_ref) << "k = " << k;
    EXPECT_EQ(got.U_ref, row.U_ref) << "k = " << k;
    EXPECT_EQ(got.U_c, row.U_c) << "k = " << k;
    EXPECT_EQ(got.Udot_c, Udot_c) << "k = " << k;
    EXPECT_EQ(controller.z_F(), z_F);
    EXPECT_EQ(controller.z_V(), z_V);
    EXPECT_EQ(controller.samples(), k + 1);
  }
}

TEST_P(SampledControllerTest, ResetGivesAFreshRun) {
  const Scenario s = sampled_scenario(GetParam());
  SimulateOptions options;
  options.record_trace = true;
  const SimulationResult run = simulate(s, options);
  ASSERT_TRUE(run.ok()) << run.message;
  SampledController used(cascade_config(s), 0.1);
  for (int k = 0; k < 37; ++k)
    used.step(0.1 * k, run.trace[k].robots, evaluate_reference(s.reference, 0.1 * k));
  ASSERT_NE(used.z_F(), Vec6::Zero());
  used.reset();
  EXPECT_EQ(used.samples(), 0);
  EXPECT_EQ(used.z_F(), Vec6::Zero());
  EXPECT_EQ(used.z_V(), Vec6::Zero());
  SampledController fresh(cascade_config(s), 0.1);
  for (int k = 0; k < 100; ++k) {
    const ReferenceSample ref = evaluate_reference(s.reference, 0.1 * k);
    const Vec6 a = used.step(0.1 * k, run.trace[k].robots, ref).U_ref;
    const Vec6 b = fresh.step(0.1 * k, run.trace[k].robots, ref).U_ref;
    ASSERT_EQ(a, b) << "k = " << k;
    ASSERT_EQ(a, run.trace[k].U_ref) << "k = " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(AllCascades, SampledControllerTest, ::testing::ValuesIn(kCascadeNames),
                         [](const auto& info) {
                           std::string n(info.param);
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

TEST(SampledControllerStatusTest, ADegenerateFormationLatchesAZeroCommandUntilReset) {
  const Scenario s = sampled_scenario("pd-smcv");
  SampledController controller(cascade_config(s), 0.1);
  const ReferenceSample ref = evaluate_reference(s.reference, 0.0);
  const ControlOutput& first = controller.step(0.0, s.initial, ref);
  ASSERT_TRUE(controller.ok());
  ASSERT_NE(first.U_ref, Vec6::Zero());
  std::vector<RobotState> collinear = s.initial;
  collinear[2].head<2>() = 2.0 * collinear[1].head<2>() - collinear[0].head<2>();  // r3 on r1-r2
  const ControlOutput& bad = controller.step(0.1, collinear, ref);
  EXPECT_EQ(controller.status(), SampledController::Status::kDegenerateFormation);
  EXPECT_EQ(bad.degeneracy, FormationDegeneracy::kCollinear);
  EXPECT_EQ(bad.U_ref, Vec6::Zero());
  EXPECT_EQ(controller.failure_reason(),
            std::string("degenerate formation: ") + describe(FormationDegeneracy::kCollinear));
  // Latched: a good formation again still gets the zero command.
  EXPECT_EQ(controller.step(0.2, s.initial, ref).U_ref, Vec6::Zero());
  EXPECT_FALSE(controller.ok());
  controller.reset();
  EXPECT_TRUE(controller.ok());
  EXPECT_EQ(controller.step(0.0, s.initial, ref).U_ref, first.U_ref);
}

TEST(SampledControllerStatusTest, NonFiniteMeasurementsGiveANonFiniteCommandStatus) {
  const Scenario s = sampled_scenario("pd-di");
  SampledController controller(cascade_config(s), 0.1);
  std::vector<RobotState> robots = s.initial;
  robots[1](3) = std::nan("");  // u of robot 2
  controller.step(0.0, robots, evaluate_reference(s.reference, 0.0));
  EXPECT_EQ(controller.status(), SampledController::Status::kNonFiniteCommand);
  EXPECT_EQ(controller.output().U_ref, Vec6::Zero());
  EXPECT_EQ(controller.failure_reason(), "non-finite command");
}

TEST(SampledControllerStatusTest, NonFinitePositionsOrReferencesAreNonFiniteNotDegenerate) {
  // A NaN or inf position or reference makes the formation's checks fail as
  // well; the status must still be the non-finite one (docs/embedding.md).
  const Scenario s = sampled_scenario("pd-smcv");
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    for (int which = 0; which < 3; ++which) {
      SampledController controller(cascade_config(s), 0.1);
      std::vector<RobotState> robots = s.initial;
      ReferenceSample ref = evaluate_reference(s.reference, 0.0);
      if (which == 0) robots[2](0) = bad;  // x of robot 3
      if (which == 1) robots[0](2) = bad;  // psi of robot 1
      if (which == 2) ref.q_d(3) = bad;    // the reference's xc
      controller.step(0.0, robots, ref);
      EXPECT_EQ(controller.status(), SampledController::Status::kNonFiniteCommand)
          << "case " << which << ", value " << bad << ": " << controller.failure_reason();
      EXPECT_EQ(controller.output().U_ref, Vec6::Zero());
    }
  }
}

TEST(SampledControllerStatusTest, RefusesABadSampleTimeOrConfiguration) {
  CascadeConfig config;
  EXPECT_THROW(SampledController(config, 0.0), InputError);
  EXPECT_THROW(SampledController(config, std::nan("")), InputError);
  config.a_m = -1.0;
  EXPECT_THROW(SampledController(config, 0.1), InputError);
}

}  // namespace
}  // namespace formtune
