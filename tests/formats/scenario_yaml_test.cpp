// Scenario files (docs/formats.md §1): every category of bad input is refused with one
// line naming the file, the key path and what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/models/presets.hpp"

namespace formtune {
namespace {

using ::testing::HasSubstr;

std::string preset_text(const char* name) { return std::string(find_scenario_preset(name)->yaml); }

/// The preset with one line replaced (or a line appended when `from` is empty).
std::string edited(const std::string& from, const std::string& to,
                   const char* preset = "paper-exp1") {
  std::string text = preset_text(preset);
  if (from.empty()) return text + to + "\n";
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

std::string error_of(const std::string& text) {
  try {
    parse_scenario(parse_yaml(text, "scenario.yaml"), YamlReader("scenario.yaml"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ScenarioYamlTest, PresetsParseToThePaperSetUp) {
  const Scenario s = load_scenario("paper-exp2");
  EXPECT_DOUBLE_EQ(s.robot.phi(0), 0.4072);
  EXPECT_EQ(s.robot.phi_model, s.robot.phi);
  EXPECT_DOUBLE_EQ(s.simulation.duration_s, 100);
  ASSERT_TRUE(s.disturbance);
  EXPECT_EQ(s.disturbance->factor, Phi::Constant(15));
  EXPECT_DOUBLE_EQ(s.controller.gains.k1(3), 5);
  EXPECT_FALSE(s.simulation.sample_time_s);
  EXPECT_EQ(cascade_name(load_scenario("paper-exp1", std::string("smc-di")).controller.kind),
            "smc-di");
}

TEST(ScenarioYamlTest, TheSpecExampleMessageIsReproduced) {
  EXPECT_EQ(error_of(edited("    kV: 1.5", "    kV: [1, 2, 3]")),
            "scenario.yaml: controller.gains.kV: expected a number or a list of 2 numbers, got a "
            "list of 3");
}

TEST(ScenarioYamlTest, EachCategoryOfBadInputIsNamed) {
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {edited("  a: 0.2", "  a: 0.2\n  mass: 3"), "robot.mass: unknown key"},
      {edited("  radius: 10\n", ""), "reference.radius: required key is missing"},
      {edited("  duration: 50", "  duration: fifty"),
       "simulation.duration: expected a number, got 'fifty'"},
      {edited("  phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]", "  phi: [0.4, 0.3]"),
       "robot.phi: expected a list of 6 numbers, got a list of 2"},
      {edited("  radius: 10", "  radius: .inf"), "reference.radius: expected a finite number"},
      {edited("  a: 0.2", "  a: -0.2"), "robot.a: expected a number > 0"},
      {edited("  phi: [0.4072,", "  phi: [0,"), "robot.phi: expected phi1 > 0"},
      {edited("  duration: 50", "  duration: 0"), "simulation.duration: expected a number > 0"},
      {edited("    QD: 7", "    QD: [7, -1]"), "controller.gains.QD[1]: expected a number > 0"},
      {edited("    lambda_pF: 1", "    lambda_pF: 0"),
       "controller.gains.lambda_pF: expected a number > 0"},
      {edited("  name: pd-smcv", "  name: pid"), "controller.name: expected one of pd, pd-di"},
      {edited("    switch: sigmoid", "    switch: bang"),
       "controller.gains.switch: expected sigmoid, tanh, sat or sign"},
      {edited("  beta: 1.0471975511965976", "  beta: 3.5"),
       "reference.beta: expected a number in (0, pi)"},
      {edited("  type: circle", "  type: square"),
       "reference.type: expected circle, lemniscate, line or waypoints, got 'square'"},
      {edited("  - {x: 11.5, y: -0.5, psi: 1.5707963267948966}\n", ""),
       "initial: expected a list of exactly 3 robots, got a list of 2 (reference.shape gives a "
       "formation of any N robots)"},
      {edited("  - {x: 9.5, y: 0.0,", "  - {x: 9.5, yy: 0.0,"), "initial[1].yy: unknown key"},
      {edited("  duration: 50", "  duration: 50\n  sample_time: 0.3"),
       "simulation.duration: expected a whole number of sample_time"},
      {edited("    switch: sigmoid", "    switch: sign"),
       "controller.gains.switch: 'sign' makes the continuous closed loop not an ODE"},
      {edited("", "disturbance: {time: -1, factor: 15}"),
       "disturbance.time: expected a number >= 0"},
      {edited("", "disturbance: {time: 1, factor: [1, 0, 1, 1, 1, 1]}"),
       "disturbance.factor: expected the factors of phi1 and phi2 > 0"},
      {edited("", "robot2: {}"), "robot2: unknown key"},
      {edited("  name: pd-smcv", "  name: pd-smcv\n  anti_windup: always"),
       "controller.anti_windup: expected none or conditional, got 'always'"},
      {edited("  name: pd-smcv", "  name: pd-smcv\n  anti_windup: conditional"),
       "controller.anti_windup: expected robot.saturation too"},
      {edited("  rate: 0.01", "  rate: 0"),
       "reference.rate: expected a nonzero number with theta: tangent"},
      {edited("", "robot: {a: 0.2"), "scenario.yaml: line"},
      {"- 1\n- 2\n", "(top level): expected a mapping, got a list of 2"},
  };
  for (const auto& c : cases) {
    const std::string message = error_of(c.text);
    EXPECT_THAT(message, HasSubstr(c.expected)) << c.expected;
    EXPECT_THAT(message, ::testing::StartsWith("scenario.yaml: "));
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
  }
}

TEST(ScenarioYamlTest, OptionalKeysTakeTheirDefaults) {
  const std::string sampled = edited("  duration: 50", "  duration: 50\n  sample_time: 0.1");
  const Scenario s = parse_scenario(parse_yaml(sampled, "s.yaml"), YamlReader("s.yaml"));
  EXPECT_DOUBLE_EQ(*s.simulation.sample_time_s, 0.1);
  EXPECT_DOUBLE_EQ(s.simulation.rtol, 1e-8);
  EXPECT_DOUBLE_EQ(s.simulation.atol, 1e-10);
  EXPECT_DOUBLE_EQ(s.initial[2](3), 0.0);
  EXPECT_FALSE(s.controller.anti_windup);
  const std::string aw =
      edited("  name: pd-smcv", "  name: pd-smcv\n  anti_windup: conditional", "paper-exp1");
  std::string with_saturation = aw;
  with_saturation.replace(with_saturation.find("  a: 0.2"), 8,
                          "  a: 0.2\n  saturation: {u_max: 1, w_max: 2}");
  EXPECT_TRUE(parse_scenario(parse_yaml(with_saturation, "s.yaml"), YamlReader("s.yaml"))
                  .controller.anti_windup);
  // sign is accepted in sampled mode.
  const std::string sign_sampled = edited("  duration: 50", "  duration: 50\n  sample_time: 0.1");
  std::string t = sign_sampled;
  t.replace(t.find("switch: sigmoid"), 15, "switch: sign");
  EXPECT_EQ(parse_scenario(parse_yaml(t, "s.yaml"), YamlReader("s.yaml"))
                .controller.gains.switch_function,
            SwitchFunction::kSign);
}

TEST(ScenarioYamlTest, ScalarGainsBroadcastAndLemniscateParses) {
  std::string t = edited("    k1: [1, 1, 2, 5, 1, 1]", "    k1: 3");
  t.replace(t.find("type: circle"), 12, "type: lemniscate");
  t.replace(t.find("theta: tangent"), 14, "theta: 0.5");
  const Scenario s = parse_scenario(parse_yaml(t, "s.yaml"), YamlReader("s.yaml"));
  EXPECT_EQ(s.controller.gains.k1, Vec6::Constant(3));
  EXPECT_EQ(s.reference.type, PathType::kLemniscate);
  EXPECT_FALSE(s.reference.theta_tangent);
  EXPECT_DOUBLE_EQ(s.reference.theta_const_rad, 0.5);
}

/// paper-exp1 with its reference replaced by `reference` (a flow map).
std::string with_reference(const std::string& reference) {
  std::string text = preset_text("paper-exp1");
  const auto at = text.find("reference:");
  const auto end = text.find("\ninitial:");
  EXPECT_NE(at, std::string::npos);
  EXPECT_NE(end, std::string::npos);
  return text.replace(at, end - at, "reference: " + reference);
}

TEST(ScenarioYamlTest, ALineReferenceParsesWithAUnitDirection) {
  const Scenario s = parse_scenario(
      parse_yaml(with_reference("{type: line, start: [1, -2], direction: [3, 4], speed: 0.2, "
                                "d1: 2, d2: 2, beta: 1.0}"),
                 "s.yaml"),
      YamlReader("s.yaml"));
  EXPECT_EQ(s.reference.type, PathType::kLine);
  EXPECT_EQ(s.reference.line_x0_m, 1.0);
  EXPECT_EQ(s.reference.line_y0_m, -2.0);
  EXPECT_DOUBLE_EQ(s.reference.line_ux, 0.6);
  EXPECT_DOUBLE_EQ(s.reference.line_uy, 0.8);
  EXPECT_EQ(s.reference.line_speed_m_per_s, 0.2);
  EXPECT_TRUE(s.reference.theta_tangent);
  EXPECT_EQ(s.validate(), "");
}

TEST(ScenarioYamlTest, ALineReferenceRefusesWhatIsNoStraightRun) {
  const std::string shape = "d1: 2, d2: 2, beta: 1.0}";
  EXPECT_EQ(error_of(with_reference("{type: line, start: [0, 0], direction: [0, 0], speed: 0.2, " +
                                    shape)),
            "scenario.yaml: reference.direction: expected a non-zero vector [dx, dy], got a list "
            "of 2");
  EXPECT_THAT(
      error_of(with_reference("{type: line, start: [0, 0], direction: [1, 0], speed: 0, " + shape)),
      HasSubstr("reference.speed: expected a number > 0"));
  EXPECT_THAT(error_of(with_reference("{type: line, start: [0, 0], direction: [1, 0], speed: -1, " +
                                      shape)),
              HasSubstr("reference.speed: expected a number > 0"));
  EXPECT_THAT(error_of(with_reference("{type: line, direction: [1, 0], speed: 1, " + shape)),
              HasSubstr("reference.start"));
  // A circle's keys are not a line's.
  EXPECT_THAT(error_of(with_reference(
                  "{type: line, start: [0, 0], direction: [1, 0], speed: 1, radius: 3, " + shape)),
              HasSubstr("radius"));
  EXPECT_THAT(
      error_of(with_reference("{type: spiral, center: [0, 0], radius: 1, rate: 1, " + shape)),
      HasSubstr("expected circle, lemniscate, line or waypoints, got 'spiral'"));
  // Not a map at all (the fuzzer's find: a scalar where the keys go).
  EXPECT_THAT(error_of(with_reference("line 2024")),
              HasSubstr("scenario.yaml: reference: expected a mapping"));
  EXPECT_THAT(error_of(with_reference("[type, line]")),
              HasSubstr("scenario.yaml: reference: expected a mapping"));
}

/// A scenario beside a waypoint file, both in a fresh directory: parsed
/// from the scenario's path, so `file:` is read relative to it.
struct WaypointScenarioFiles {
  std::filesystem::path dir;
  WaypointScenarioFiles() {
    dir = std::filesystem::temp_directory_path() /
          ("formtune-waypoints-" + std::to_string(::getpid()) + "-" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir / "paths");
  }
  ~WaypointScenarioFiles() { std::filesystem::remove_all(dir); }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
  }
  /// parse_scenario_file of scenario.yaml holding `reference`, or its message.
  std::string error_of(const std::string& reference, Scenario* out = nullptr) const {
    write("scenario.yaml", with_reference(reference));
    try {
      const Scenario s = load_scenario((dir / "scenario.yaml").string());
      if (out) *out = s;
    } catch (const InputError& e) {
      return e.what();
    }
    return "(accepted)";
  }
};

/// The line x = 10 + 0.1 t, y = 0 sampled at t = 0, 10, ..., 60 s.
std::string straight_rows(const std::string& header = "t,x,y") {
  std::string text = "# a straight run\n" + header + "\n";
  for (int i = 0; i <= 6; ++i)
    text += std::to_string(10 * i) + "," + std::to_string(10 + i) + ",0\n";
  return text;
}

TEST(ScenarioYamlTest, AWaypointFileIsReadBesideTheScenario) {
  const WaypointScenarioFiles files;
  files.write("paths/run.csv", straight_rows());
  Scenario s;
  ASSERT_EQ(files.error_of("{type: waypoints, file: paths/run.csv, d1: 2, d2: 2, beta: 1.0}", &s),
            "(accepted)");
  EXPECT_EQ(s.reference.type, PathType::kWaypoints);
  ASSERT_TRUE(s.reference.waypoints);
  EXPECT_EQ(s.reference.waypoints->size(), 7u);
  EXPECT_EQ(s.reference.waypoints_file, (files.dir / "paths/run.csv").string());
  EXPECT_TRUE(s.reference.theta_tangent);
  const ReferenceSample r = evaluate_reference(s.reference, 25.0);
  EXPECT_NEAR(r.q_d(kXc), 12.5, 1e-12);
  EXPECT_NEAR(r.qdot_d(kXc), 0.1, 1e-12);
  EXPECT_NEAR(r.q_d(kTheta), std::numbers::pi / 2, 1e-12);  // along +x: theta = atan2(1, 0)
  // A constant heading instead of the tangent.
  ASSERT_EQ(files.error_of("{type: waypoints, file: paths/run.csv, d1: 2, d2: 2, beta: 1.0, "
                           "theta: 0.25}",
                           &s),
            "(accepted)");
  EXPECT_EQ(evaluate_reference(s.reference, 25.0).q_d(kTheta), 0.25);
}

TEST(ScenarioYamlTest, InlineWaypointListsAndATimelessPath) {
  const WaypointScenarioFiles files;
  Scenario s;
  ASSERT_EQ(files.error_of("{type: waypoints, t: [0, 10, 20, 30, 40, 50, 60], x: [10, 11, 12, "
                           "13, 14, 15, 16], y: [0, 0, 0, 0, 0, 0, 0], theta: [0, 0, 0, 0, 0, 0, "
                           "0.5], d1: 2, d2: 2, beta: 1.0}",
                           &s),
            "(accepted)");
  EXPECT_TRUE(s.reference.waypoints_file.empty());
  EXPECT_TRUE(s.reference.waypoints->has_theta());
  EXPECT_FALSE(s.reference.theta_tangent);
  EXPECT_NEAR(evaluate_reference(s.reference, 0.0).q_d(kTheta), 0.0, 1e-12);
  EXPECT_NEAR(evaluate_reference(s.reference, 60.0).q_d(kTheta), 0.5, 1e-12);
  // x, y only, timed at 0.1 m/s: 6 m in 60 s.
  ASSERT_EQ(files.error_of("{type: waypoints, x: [10, 11, 12, 13, 14, 15, 16], y: [0, 0, 0, 0, 0, "
                           "0, 0], speed: 0.1, d1: 2, d2: 2, beta: 1.0}",
                           &s),
            "(accepted)");
  EXPECT_NEAR(s.reference.waypoints->t_end_s(), 60.0, 1e-9);
  EXPECT_EQ(s.reference.waypoints_speed_m_per_s, 0.1);
}

TEST(ScenarioYamlTest, AWaypointReferenceRefusesEachBadInputNamingTheKey) {
  const WaypointScenarioFiles files;
  files.write("run.csv", straight_rows());
  files.write("short.csv", "t,x,y\n0,0,0\n60,1,0\n");
  files.write("late.csv", straight_rows());
  files.write("turns.csv",
              "t,x,y,theta\n0,10,0,0\n10,11,0,0\n20,12,0,0\n30,13,0,0\n40,14,0,"
              "0\n50,15,0,0\n60,16,0,0\n");
  const std::string shape = ", d1: 2, d2: 2, beta: 1.0}";
  const std::string run = (files.dir / "run.csv").string();
  EXPECT_THAT(files.error_of("{type: waypoints, file: missing.csv" + shape),
              HasSubstr("scenario.yaml: reference.file: " + (files.dir / "missing.csv").string()));
  EXPECT_THAT(files.error_of("{type: waypoints, file: short.csv" + shape),
              HasSubstr("reference.file: " + (files.dir / "short.csv").string() +
                        ": line 4, column 1: too few samples: 2 rows, need at least 6"));
  EXPECT_THAT(files.error_of("{type: waypoints, file: run.csv, speed: 0.1" + shape),
              HasSubstr("has a t column and the scenario gives reference.speed"));
  EXPECT_THAT(files.error_of("{type: waypoints, file: run.csv, speed: 0" + shape),
              HasSubstr("reference.speed: expected a number > 0"));
  EXPECT_THAT(files.error_of("{type: waypoints, file: run.csv, x: [1, 2]" + shape),
              HasSubstr("reference.x: expected the rows in reference.file or in lists, not both"));
  EXPECT_THAT(files.error_of("{type: waypoints, file: turns.csv, theta: tangent" + shape),
              HasSubstr("reference.theta: expected no theta key: the file's theta column sets "
                        "the heading"));
  EXPECT_THAT(
      files.error_of("{type: waypoints, t: [0, 1, 2, 3, 4, 5], x: [0, 1, 2, 3, 4, 5]" + shape),
      HasSubstr("reference: expected reference.file, or the lists x and y"));
  EXPECT_THAT(files.error_of("{type: waypoints, t: [0, 1, 2, 3, 4, 5], x: [0, 1, 2, 3, 4, a], y: "
                             "[0, 0, 0, 0, 0, 0]" +
                             shape),
              HasSubstr("reference.x[5]: expected a number, got 'a'"));
  EXPECT_THAT(files.error_of("{type: waypoints, t: [0, 1, 1, 3, 4, 5], x: [0, 1, 2, 3, 4, 5], y: "
                             "[0, 0, 0, 0, 0, 0]" +
                             shape),
              HasSubstr("reference: row 2 (t): time must be strictly increasing, got 1 after 1"));
  EXPECT_THAT(files.error_of("{type: waypoints, file: run.csv, radius: 3" + shape),
              HasSubstr("reference.radius: unknown key"));
  EXPECT_THAT(files.error_of("{type: waypoints, file: run.csv, theta: [0, 1]" + shape),
              HasSubstr("reference.theta: expected 'tangent' or a number with reference.file "
                        "(theta rows go in the file's theta column)"));
  EXPECT_THAT(files.error_of("{type: waypoints, t: 3, x: [0, 1, 2, 3, 4, 5], y: [0, 0, 0, 0, 0, "
                             "0]" +
                             shape),
              HasSubstr("reference.t: expected a list of numbers, got '3'"));
  EXPECT_THAT(files.error_of("{type: waypoints, t: [0, 1, 2, 3, 4, 5], x: [0, 1, 2, 3, 4, .inf], "
                             "y: [0, 0, 0, 0, 0, 0]" +
                             shape),
              HasSubstr("reference.x[5]: expected a finite number"));
  EXPECT_THAT(files.error_of("{type: waypoints, t: [0, 1, 2, 3, 4, 5], x: [0, 1, 2, 3, 4, 5], y: "
                             "[0, 0, 0, 0, 0]" +
                             shape),
              HasSubstr("scenario.yaml: reference: the columns differ in length (x 6, y 5, t 6, "
                        "theta 0)"));
  // paper-exp1 runs 50 s: a path from t = 0 to 40 s does not cover it.
  files.write("brief.csv", "t,x,y\n0,10,0\n8,11,0\n16,12,0\n24,13,0\n32,14,0\n40,15,0\n");
  EXPECT_THAT(files.error_of("{type: waypoints, file: brief.csv" + shape),
              HasSubstr("simulation.duration: the run [0, 50] s must lie within the waypoints' "
                        "time span [0, 40] s (" +
                        (files.dir / "brief.csv").string() + ")"));
  files.write("starts-late.csv", "t,x,y\n1,10,0\n12,11,0\n24,12,0\n36,13,0\n48,14,0\n60,15,0\n");
  EXPECT_THAT(files.error_of("{type: waypoints, file: starts-late.csv" + shape),
              HasSubstr("within the waypoints' time span [1, 60] s"));
  // A path that never moves has no tangent.
  EXPECT_THAT(files.error_of("{type: waypoints, t: [0, 10, 20, 30, 40, 50, 60], x: [1, 1, 1, 1, 1, "
                             "1, 1], y: [0, 0, 0, 0, 0, 0, 0]" +
                             shape),
              HasSubstr("reference.theta: the waypoint path never moves"));
}

TEST(ScenarioYamlTest, ValidateRefusesAnInconsistentWaypointReference) {
  // What a C++ caller can build but the reader never makes.
  Scenario s = load_scenario("paper-exp1");
  s.reference.type = PathType::kWaypoints;
  EXPECT_EQ(s.validate(), "reference: a waypoint path without its waypoints");
  const std::vector<double> t = {0, 10, 20, 30, 40, 50}, x = {10, 11, 12, 13, 14, 15}, y(6, 0.0),
                            theta(6, 0.5);
  s.reference.waypoints = std::make_shared<const WaypointPath>(t, x, y, theta);
  s.reference.theta_tangent = true;
  EXPECT_THAT(s.validate(), HasSubstr("reference.theta: the waypoints' theta column sets the "
                                      "heading"));
  s.reference.theta_tangent = false;
  EXPECT_EQ(s.validate(), "");
  s.reference.waypoints = std::make_shared<const WaypointPath>(t, std::vector<double>(6, 1.0), y);
  s.reference.theta_tangent = true;
  EXPECT_THAT(s.validate(), HasSubstr("reference.theta: the waypoint path never moves"));
}

TEST(ScenarioYamlTest, AFromPathThatIsNoFileSaysWhatItIs) {
  // {from: PATH} naming a directory or a device is not "no such file": the
  // message says what is there (relative paths are beside the scenario).
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  auto error_in = [&](const std::string& from, const std::string& to) {
    try {
      parse_scenario(parse_yaml(edited(from, to), "scenario.yaml"), YamlReader("scenario.yaml"),
                     ScenarioOverrides{}, dir);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  const std::string phi = "phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]";
  EXPECT_THAT(error_in(phi, "phi: {from: " + dir.string() + "}"),
              HasSubstr("robot.phi.from: expected an identified-robot file, got '" + dir.string() +
                        "': a directory"));
  EXPECT_THAT(error_in(phi, "phi: {from: /dev/zero}"),
              HasSubstr("got '/dev/zero': not a regular file (a device, FIFO or socket)"));
  EXPECT_THAT(error_in(phi, "phi: {from: no-such-robot.yaml}"),
              HasSubstr("got 'no-such-robot.yaml': no such file"));
  // The preset ends with its controller block: replace it whole.
  std::string text = preset_text("paper-exp1");
  text = text.substr(0, text.find("controller:")) + "controller: {from: /dev/null}\n";
  try {
    parse_scenario(parse_yaml(text, "scenario.yaml"), YamlReader("scenario.yaml"),
                   ScenarioOverrides{}, dir);
    ADD_FAILURE() << "accepted controller.from: /dev/null";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("controller.from: expected a controller file, got "
                                    "'/dev/null': not a regular file"));
  }
}

TEST(ScenarioYamlTest, UnknownSourceNamesThePresets) {
  try {
    load_scenario("no-such-scenario");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("no such file, and not a preset (presets: paper-exp1, paper-exp2)"));
  }
}

}  // namespace
}  // namespace formtune

// The divergence bounds (simulation.divergence) are read and checked.
namespace formtune {
namespace {

using ::testing::HasSubstr;

TEST(Divergence, BoundsAreReadAndChecked) {
  const std::string base(R"(robot: {a: 0.2, phi: [0.4, 0.3, 0, 1, 0, 1]}
reference: {center: [1, 1], radius: 10, rate: 0.01, d1: 2, d2: 2, beta: 1.0471975511965976}
initial: [{x: 10.5, y: 1.5, psi: 1.57}, {x: 9.5, y: 0, psi: 1.57}, {x: 11.5, y: -0.5, psi: 1.57}]
controller: {name: pd}
)");
  const Scenario s = parse_scenario(
      parse_yaml(base + "simulation: {duration: 5, divergence: {max_speed: 7, max_command: 9}}\n",
                 "d.yaml"),
      YamlReader("d.yaml"));
  EXPECT_EQ(s.simulation.max_speed, 7.0);
  EXPECT_EQ(s.simulation.max_command, 9.0);
  try {
    parse_scenario(
        parse_yaml(base + "simulation: {duration: 5, divergence: {max_speed: 0}}\n", "d.yaml"),
        YamlReader("d.yaml"));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("d.yaml: simulation.divergence.max_speed: expected a number > 0"));
  }
}

}  // namespace
}  // namespace formtune
