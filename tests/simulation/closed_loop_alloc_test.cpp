// The closed-loop right-hand sides allocate no memory (STYLE.md §11):
// every global operator new in this binary is counted while the continuous
// right-hand side, its quadratures and the sampled right-hand side run for
// every cascade, and while SampledController::step and SampledPlant::advance
// run a sampled loop.
#include <gtest/gtest.h>

#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/simulation/sampled_plant.hpp"
#include "formtune/controllers/sampled_controller.hpp"

#include "allocation_counter.hpp"

namespace formtune {
namespace {

/// The reference as a waypoint path through 200 rows of itself, with a
/// theta column when `with_theta` (docs/model.md §3.7): its evaluation is in
/// every right-hand side and control step, so it must allocate nothing too.
ReferenceSpec as_waypoints(const ReferenceSpec& ref, bool with_theta) {
  std::vector<double> t, theta;
  for (int i = 0; i < 200; ++i) {
    t.push_back(0.5 * i);
    theta.push_back(-0.01 * 0.5 * i);
  }
  return sampled_as_waypoints(ref, t, with_theta ? &theta : nullptr);
}

TEST(ClosedLoopAllocationTest, RightHandSidesAllocateNothing) {
  for (int path = 0; path < 3; ++path)
    for (auto name : kCascadeNames) {
      Scenario s = load_scenario("paper-exp1", std::string(name));
      if (path > 0) s.reference = as_waypoints(s.reference, path == 2);
      s.robot.saturation = Saturation{0.75, 1.745};
      detail::ClosedLoop loop(s);
      detail::SampledPlantRhs plant_rhs(s.reference, s.robot.a_m, s.robot.phi);
      double y[detail::kSampledStates] = {};
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 5; ++k) y[5 * i + k] = s.initial[i](k);
      y[3] = 0.1;
      y[9] = -0.05;
      double ydot[detail::kSampledStates], yQdot[detail::kQuadratures];
      plant_rhs.held_U_ref_ << 0.2, 0.1, 0.3, -0.1, 0.1, 0.0;
      const long before = testing::allocations();
      bool ok = true;
      for (int k = 0; k < 1000; ++k) {
        const double t = 0.01 * k;
        ok = loop.continuous_rhs(t, y, ydot) && ok;
        ok = loop.quadrature_rhs(t, y, yQdot) && ok;
        ok = plant_rhs(t, y, ydot) && ok;
      }
      EXPECT_EQ(testing::allocations() - before, 0) << name << ", path " << path;
      EXPECT_TRUE(ok) << name;
    }
}

TEST(ClosedLoopAllocationTest, TheSampledControllerAndPlantAllocateNothingPerSample) {
  for (int path = 0; path < 2; ++path)
    for (auto name : kCascadeNames) {
      Scenario s = load_scenario("paper-exp2", std::string(name));
      s.simulation.sample_time_s = 0.1;
      s.simulation.duration_s = 60.0;  // crosses the disturbance at 50 s
      if (path > 0) s.reference = as_waypoints(s.reference, false);
      s.robot.saturation = Saturation{0.75, 1.745};
      SampledPlant plant(s);
      SampledController controller(cascade_config(s), 0.1);
      std::vector<RobotState> robots(3);  // read_robots fills it without allocating
      auto robots_now = [&]() -> const std::vector<RobotState>& {
        plant.read_robots(robots);
        return robots;
      };
      const long before = testing::allocations();
      for (long k = 0; k < 600; ++k) {
        const double t_k = 0.1 * k;
        const ControlOutput& out =
            controller.step(t_k, robots_now(), evaluate_reference(s.reference, t_k));
        if (!controller.ok() || plant.advance(out.U_ref, 0.1 * (k + 1)) != SimulationStatus::kOk)
          break;
      }
      EXPECT_EQ(testing::allocations() - before, 0) << name;
      EXPECT_TRUE(controller.ok() && plant.ok()) << name << ": " << plant.message();
      EXPECT_NEAR(plant.time_s(), 60.0, 1e-9) << name;
    }
}

TEST(ClosedLoopTest, BetweenSampleErrorMatchesTheControllers) {
  // formation_error (one atan2 for theta~) against q_d - q with the wrap.
  for (PathType path : {PathType::kCircle, PathType::kLemniscate}) {
    for (bool tangent : {true, false}) {
      ReferenceSpec ref;
      ref.type = path;
      ref.rate_rad_per_s = 0.3;
      ref.theta_tangent = tangent;
      ref.theta_const_rad = 2.5;
      for (int k = 0; k < 200; ++k) {
        const double t = 0.37 * k;
        Vec6 h;
        h << 10.5 + std::sin(t), 1.5, 9.5, 0.0 + std::cos(2 * t), 11.5, -0.5 + 3 * std::sin(t);
        const ReferenceSample r = evaluate_reference(ref, t);
        Vec6 expected = r.q_d - formation_q<double>(h);
        expected(kTheta) = wrap_angle(expected(kTheta));
        const Vec6 e = detail::formation_error(ref, t, h);
        for (int j = 0; j < 6; ++j) EXPECT_NEAR(e(j), expected(j), 1e-12) << j << " t " << t;
      }
    }
  }
}

TEST(ClosedLoopAllocationTest, TheCounterSeesAllocations) {
  const long before = testing::allocations();
  auto* p = new std::vector<double>(10);
  // The buffer's address escapes, so the compiler cannot elide its
  // allocation (GCC may drop an unused new/delete pair once inlined).
  asm volatile("" : : "r"(p->data()) : "memory");
  delete p;
  EXPECT_GE(testing::allocations() - before, 2);
}

// N robots (docs/model.md §4.7): the virtual structure's right-hand sides,
// SampledControllerN::step and SampledPlant::advance allocate nothing either
// (a ring of 20 through a shape change: the laws' vectors are fixed storage).
TEST(ClosedLoopAllocationTest, NRobotsAllocateNothing) {
  for (auto name : kCascadeNames) {
    Scenario s =
        load_scenario(std::string(FORMTUNE_SOURCE_DIR) + "/examples/formations/line-abreast-8.yaml",
                      std::string(name));
    const detail::LoopLayout layout{8};
    detail::ClosedLoopT<kAnyFormation> loop(s);
    detail::SampledPlantRhsT<double, kAnyFormation> plant_rhs(s.reference, s.robot.a_m, s.robot.phi,
                                                              8);
    std::vector<double> y(static_cast<std::size_t>(layout.sampled_states()), 0.0);
    for (int i = 0; i < 8; ++i)
      for (int k = 0; k < 5; ++k) y[static_cast<std::size_t>(5 * i + k)] = s.initial[i](k);
    std::vector<double> ydot(y.size()), yQdot(static_cast<std::size_t>(layout.quadratures()));
    plant_rhs.held_U_ref_.setConstant(0.1);
    long before = testing::allocations();
    bool ok = true;
    for (int k = 0; k < 300; ++k) {
      const double t = 0.1 * k;  // through the change at 20 s to 35 s
      ok = loop.continuous_rhs(t, y.data(), ydot.data()) && ok;
      ok = loop.quadrature_rhs(t, y.data(), yQdot.data()) && ok;
      ok = plant_rhs(t, y.data(), ydot.data()) && ok;
    }
    EXPECT_EQ(testing::allocations() - before, 0) << name;
    EXPECT_TRUE(ok) << name;

    s.simulation.sample_time_s = 0.1;
    SampledPlant plant(s);
    SampledControllerN controller(cascade_config(s), 0.1);
    std::vector<RobotState> robots(8);
    ReferenceSampleN ref(16);
    ShapeAtTime shape(8);
    before = testing::allocations();
    for (long k = 0; k < 400; ++k) {
      const double t_k = 0.1 * k;
      plant.read_robots(robots);
      evaluate_reference(s.reference, t_k, ref, shape);
      const ControlOutputN& out = controller.step(t_k, robots, ref);
      if (!controller.ok() || plant.advance(std::span<const double>(out.U_ref.data(), 16),
                                            0.1 * (k + 1)) != SimulationStatus::kOk)
        break;
    }
    EXPECT_EQ(testing::allocations() - before, 0) << name;
    EXPECT_TRUE(controller.ok() && plant.ok()) << name << ": " << plant.message();
    EXPECT_NEAR(plant.time_s(), 40.0, 1e-9) << name;
  }
}

}  // namespace
}  // namespace formtune
