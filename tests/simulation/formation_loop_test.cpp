// N robots in the virtual structure (docs/model.md §2.7, §4.7) through the
// whole simulator: the triangle's shape given as reference.shape leads the
// robots to the triangle's own desired points, the examples converge in both
// modes, the sampled mode approaches the continuous one as Ts shrinks, and a
// scenario file's bad shapes and gains are refused naming the key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>

#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune {
namespace {

namespace fs = std::filesystem;

Scenario example(const std::string& name) {
  return load_scenario(std::string(FORMTUNE_SOURCE_DIR) + "/examples/formations/" + name + ".yaml");
}

/// The largest |q~_j| of the last trace row (theta wrapped).
double final_error(const SimulationResult& r) {
  const TraceSample& last = r.trace.back();
  Eigen::VectorXd e = last.q_d - last.q;
  e(e.size() - 1) = wrap_angle(e(e.size() - 1));
  return e.cwiseAbs().maxCoeff();
}

// The triangle's desired points (d1, d2, beta, formation_inverse at xc = yc =
// theta = 0) as a shape describe the same desired robot points: the two
// cluster spaces are two controllers of one goal, so after 80 s both leave
// every robot at the same place (each within its own convergence, 1e-3 m:
// both errors decay exponentially from about 1 m, e^-5 and below by then).
TEST(FormationLoop, TheTrianglesShapeLeadsToTheTrianglesPoints) {
  Scenario triangle = load_scenario("paper-exp1", std::string("pd-smcv"));
  triangle.simulation.duration_s = 80.0;
  Vec6 q_d = Vec6::Zero();
  q_d(kD1) = triangle.reference.d1_m;
  q_d(kD2) = triangle.reference.d2_m;
  q_d(kBeta) = triangle.reference.beta_rad;
  const Vec6 h = formation_inverse<double>(q_d);
  Scenario structure = triangle;
  auto shapes = std::make_shared<FormationShapes>();
  for (int i = 0; i < 3; ++i) shapes->initial.points.push_back({h(2 * i), h(2 * i + 1)});
  structure.reference.shape = shapes;
  structure.controller.gains = virtual_structure_gains(3);
  for (const bool sampled : {false, true}) {
    if (sampled) triangle.simulation.sample_time_s = structure.simulation.sample_time_s = 0.05;
    const SimulationResult a = simulate(triangle), b = simulate(structure);
    ASSERT_TRUE(a.ok()) << a.message;
    ASSERT_TRUE(b.ok()) << b.message;
    EXPECT_EQ(b.variables, (std::vector<std::string>{"rho1", "bx2", "by2", "xc", "yc", "theta"}));
    for (int i = 0; i < 3; ++i)
      EXPECT_LT((a.final_robots[i].head<2>() - b.final_robots[i].head<2>()).norm(), 1e-3)
          << "robot " << i + 1 << (sampled ? " sampled" : " continuous");
  }
}

// The examples converge: every |q~_j| below 2 cm at the end (the wedge and
// the ring; 3 cm sampled, where the held command lags the moving reference); the sampled ISE
// approaches the continuous one as Ts shrinks (zero-order hold: the difference is O(Ts)).
TEST(FormationLoop, TheExamplesConvergeInBothModes) {
  for (const char* name : {"wedge-5", "ring-20"}) {
    Scenario s = example(name);
    SimulateOptions options;
    options.record_trace = true;
    const SimulationResult continuous = simulate(s, options);
    ASSERT_TRUE(continuous.ok()) << name << ": " << continuous.message;
    EXPECT_EQ(continuous.metrics.ise.size(), 2 * static_cast<int>(s.initial.size()));
    EXPECT_LT(final_error(continuous), 0.02) << name;
    double previous_gap = HUGE_VAL;
    for (const double Ts : {0.1, 0.025}) {
      s.simulation.sample_time_s = Ts;
      const SimulationResult sampled = simulate(s, options);
      ASSERT_TRUE(sampled.ok()) << name << ": " << sampled.message;
      EXPECT_LT(final_error(sampled), 0.03) << name << " Ts = " << Ts;  // the hold's lag
      const double gap = std::abs(sampled.metrics.ise.sum() / continuous.metrics.ise.sum() - 1.0);
      EXPECT_LT(gap, previous_gap) << name << " Ts = " << Ts;
      previous_gap = gap;
    }
    EXPECT_LT(previous_gap, 0.05) << name;
  }
}

// The line abreast of 8 turns into a column and holds it: at the end robot i
// is 1.5 (i - 1) m behind robot 1 along the path (+x), within 5 cm.
TEST(FormationLoop, ALineAbreastBecomesAColumn) {
  const SimulationResult r = simulate(example("line-abreast-8"));
  ASSERT_TRUE(r.ok()) << r.message;
  for (int i = 1; i < 8; ++i) {
    const Eigen::Vector2d gap = r.final_robots[0].head<2>() - r.final_robots[i].head<2>();
    EXPECT_NEAR(gap.x(), 1.5 * i, 0.05) << "robot " << i + 1;
    EXPECT_NEAR(gap.y(), 0.0, 0.05) << "robot " << i + 1;
  }
}

// A line of robots is no degeneracy in this space; robot 1 at the centroid is.
TEST(FormationLoop, OnlyRobotOneAtTheCentroidIsDegenerate) {
  Scenario s = example("wedge-5");
  s.simulation.duration_s = 1.0;
  for (int i = 0; i < 5; ++i) s.initial[i].head<2>() << 2.0 * i, 0.0;  // in a line
  EXPECT_TRUE(simulate(s).ok());
  s.initial[0].head<2>() << 5.0, 0.0;  // robot 1 at the centroid: the others' mean is (5, 0)
  const SimulationResult r = simulate(s);
  EXPECT_EQ(r.status, SimulationStatus::kDegenerateFormation);
  EXPECT_THAT(r.message, ::testing::HasSubstr("robot 1 at the centroid"));
}

/// The wedge example with `replace` substituted for `find` in its text.
std::string wedge_with(const std::string& find, const std::string& replace) {
  std::ifstream in(std::string(FORMTUNE_SOURCE_DIR) + "/examples/formations/wedge-5.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = text.find(find);
  EXPECT_NE(at, std::string::npos) << find;
  if (at != std::string::npos) text.replace(at, find.size(), replace);
  const fs::path path = fs::temp_directory_path() / "formtune-formation-loop-test.yaml";
  std::ofstream(path) << text;
  return path.string();
}

std::string refusal(const std::string& path) {
  try {
    load_scenario(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(FormationLoop, BadShapesAndGainsNameTheKey) {
  const std::string shape = "shape: [[0, 2], [-1.5, 0.5], [1.5, 0.5], [-3, -1], [3, -1]]";
  EXPECT_THAT(refusal(wedge_with(shape, "shape: [[0, 2]]")),
              ::testing::HasSubstr("reference.shape: expected a list of at least 2 points"));
  EXPECT_THAT(refusal(wedge_with(shape, "shape: [[0, 2], [-1.5, 0.5], [1.5, 0.5], [-3, -1]]")),
              ::testing::HasSubstr("initial: expected a list of 4 robots (one per point of "
                                   "reference.shape), got a list of 5"));
  EXPECT_THAT(refusal(wedge_with(shape, "shape: [[0, 2], [-1.5, 0.5], [0, 2], [-3, -1], [3, -1]]")),
              ::testing::HasSubstr("reference.shape: points 1 and 3 coincide"));
  EXPECT_THAT(
      refusal(wedge_with(shape, "shape: [[0, 0], [-1, 0.5], [1, 0.5], [-1, -0.5], [1, -0.5]]")),
      ::testing::HasSubstr("reference.shape: robot 1's point is at the shape's centroid"));
  EXPECT_THAT(
      refusal(wedge_with(shape, "shape: [[0, .nan], [-1.5, 0.5], [1.5, 0.5], [-3, -1], [3, -1]]")),
      ::testing::HasSubstr("reference.shape"));
  EXPECT_THAT(refusal(wedge_with("theta: tangent", "theta: tangent\n  d1: 2")),
              ::testing::HasSubstr("reference.d1: expected no d1 with reference.shape"));
  EXPECT_THAT(refusal(wedge_with("name: pd-smcv", "name: pd-smcv\n  gains: {k1: [1, 2, 3]}")),
              ::testing::HasSubstr("controller.gains.k1: expected a number or a list of 10 "
                                   "numbers (2N for 5 robots), got a list of 3"));
  // A scalar applies to all 2N, a list of 2N sets each.
  EXPECT_EQ(refusal(wedge_with("name: pd-smcv", "name: pd-smcv\n  gains: {k1: 2}")), "accepted");
  EXPECT_EQ(load_scenario(wedge_with("name: pd-smcv", "name: pd-smcv\n  gains: {k1: 2}"))
                .controller.gains.k1,
            FormationVec::Constant(10, 2.0));
  EXPECT_THAT(
      refusal(wedge_with("theta: tangent",
                         "theta: tangent\n  shape_changes: [{time: 5, duration: 0, shape: []}]")),
      ::testing::HasSubstr("reference.shape_changes[0].shape: expected a list of at least 2"));
  EXPECT_THAT(refusal(wedge_with(shape, "d1: 2\n  d2: 2\n  beta: 1\n  shape_changes: []")),
              ::testing::HasSubstr("reference.shape_changes: expected reference.shape with it"));
  std::string too_many = "shape: [";
  for (int i = 0; i <= kMaxRobots; ++i) too_many += (i ? ", [" : "[") + std::to_string(i) + ", 1]";
  EXPECT_THAT(refusal(wedge_with(shape, too_many + "]")),
              ::testing::HasSubstr("reference.shape: expected at most 128 points, got 129"));
}

}  // namespace
}  // namespace formtune
