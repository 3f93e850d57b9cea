// The controller file through the program (docs/formats.md §6): tune --out
// writes the winning cascade; simulate with it (--controller-file, or a
// scenario's controller: {from: FILE}) gives the tuned cost exactly; the
// identified-robot file feeds robot.phi and robot.phi_model; bad controller
// and robot files exit 2 naming the file, the key and what was expected.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_helpers.hpp"
#include "formtune/formats/controller_file.hpp"
#include "formtune/formats/scenario_yaml.hpp"

namespace formtune {
namespace {

using testing::read_text;
using testing::run_formtune;
using testing::write_temp_file;

std::string q(const std::filesystem::path& p) {
  // (Appended piecewise: GCC 12 warns falsely on "'" + s + "'", -Wrestrict.)
  std::string s(1, '\'');
  s += p.string();
  s += '\'';
  return s;
}

std::string preset(const char* name) {
  return read_text(std::string(FORMTUNE_SOURCE_DIR) + "/models/presets/" + name + ".yaml");
}

/// paper-exp1, 20 s, sampled at 0.1 s, with saturation and its own phi_model.
std::string sampled_scenario_text() {
  std::string t = preset("paper-exp1");
  t.replace(t.find("  duration: 50\n"), 15, "  duration: 20\n  sample_time: 0.1\n");
  t.replace(t.find("  phi: ["), 8,
            "  saturation: {u_max: 0.75, w_max: 1.745}\n"
            "  phi_model: [0.41, 0.29, -0.03, 1.0, -0.0004, 0.99]\n  phi: [");
  return t;
}

/// The scenario text with its controller replaced by `controller` (one line).
std::string with_controller(std::string text, const std::string& controller) {
  return text.substr(0, text.find("controller:")) + controller + "\n";
}

/// The tuned cost w . ISE + effort E with w = 1, from simulate --json, in the
/// tuner's arithmetic (tuning/gains/cost.cpp; with one scenario of weight 1
/// and one plant its further steps, 0 + c, c / 1 and 1 c, are exact).
double cost_of(const nlohmann::json& sim, double effort_weight) {
  Vec6 ise;
  for (int j = 0; j < 6; ++j) ise(j) = sim["ise"][kFormationNames[j]].get<double>();
  return Vec6::Ones().dot(ise) + effort_weight * sim["effort"].get<double>();
}

TEST(ControllerFileCliTest, TuneOutThenSimulateGivesTheTunedCostExactly) {
  const auto scenario = write_temp_file("rt-scenario.yaml", sampled_scenario_text());
  const auto tuning = write_temp_file("rt-tune.yaml", R"(scenarios:
  - {scenario: rt-scenario.yaml}
controller: [smc-di, pd-smcv]
tune:
  k1: {lower: 0.1, upper: 20, scale: log}
  QD: {lower: 0.5, upper: 20, scale: log}
  delta_c: {lower: 0.05, upper: 5, scale: log}
objective: {effort: 0.001}
optimizer: {threads: 2, max_evaluations: 10}
)");
  const auto out = tuning.parent_path() / "rt-tuned.yaml";
  const auto tuned = run_formtune("tune " + q(tuning) + " --json --out " + q(out));
  ASSERT_EQ(tuned.exit_status, 0) << tuned.err;
  const nlohmann::json t = nlohmann::json::parse(tuned.out);
  const std::string winner = t["ranking"][0].get<std::string>();
  double tuned_cost = 0.0;
  for (const auto& r : t["results"])
    if (r["controller"] == winner) tuned_cost = r["cost"]["final"].get<double>();
  const ControllerFile file = load_controller_file(out.string());
  EXPECT_EQ(cascade_name(file.config.kind), winner);
  ASSERT_TRUE(file.sample_time_s);
  EXPECT_EQ(*file.sample_time_s, 0.1);
  EXPECT_TRUE(file.config.saturate);
  EXPECT_EQ(file.config.phi_model(0), 0.41);

  // --controller-file on the scenario, and on the same scenario whose
  // controller is {from: FILE} (relative to the scenario file) without its
  // own phi_model, saturation and sample time (the file supplies them).
  const auto via_option =
      run_formtune("simulate " + q(scenario) + " --json --controller-file " + q(out));
  ASSERT_EQ(via_option.exit_status, 0) << via_option.err;
  EXPECT_EQ(cost_of(nlohmann::json::parse(via_option.out), 0.001), tuned_cost);
  std::string bare = preset("paper-exp1");
  bare.replace(bare.find("  duration: 50\n"), 15, "  duration: 20\n");
  const auto from_file =
      write_temp_file("rt-from.yaml", with_controller(bare, "controller: {from: rt-tuned.yaml}"));
  const auto via_from = run_formtune("simulate " + q(from_file) + " --json");
  ASSERT_EQ(via_from.exit_status, 0) << via_from.err;
  EXPECT_EQ(via_from.out, via_option.out);
  // The file's own text round-trips.
  EXPECT_EQ(controller_file_yaml(load_controller_file(out.string())), controller_file_yaml(file));
}

TEST(ControllerFileCliTest, RobotFilesFeedPhiAndPhiModel) {
  const auto robot = write_temp_file("rt-robot.yaml", R"(# as formtune identify --out writes it
phi: [0.3037, 0.2768, -0.0004018, 0.9835, 0.003818, 1.0725]
std_error: [0.001, 0.001, null, 0.001, null, 0.001]
covariance: [[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0]]
)");
  std::string text = preset("paper-exp1");
  const std::string phi_line = "  phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]\n";
  text.replace(text.find(phi_line), phi_line.size(),
               "  phi: {from: rt-robot.yaml}\n  phi_model: {from: rt-robot.yaml}\n");
  const auto scenario = write_temp_file("rt-robot-scenario.yaml", text);
  const Scenario s = load_scenario(scenario.string());
  EXPECT_EQ(s.robot.phi,
            (Phi() << 0.3037, 0.2768, -0.0004018, 0.9835, 0.003818, 1.0725).finished());
  EXPECT_EQ(s.robot.phi_model, s.robot.phi);
  const auto r = run_formtune("simulate " + q(scenario) + " --json");
  EXPECT_EQ(r.exit_status, 0) << r.err;
}

struct BadFile {
  const char* name;
  const char* text;
  const char* message;  // after "formtune: <file>: "
};

TEST(ControllerFileCliTest, ARobotFilesDeadTimeIsThePlantsInSampledMode) {
  // The identified robot's delay_s is part of the plant robot.phi names.
  const std::string phi_line = "  phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]\n";
  const auto robot =
      write_temp_file("delay-robot.yaml",
                      "phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]\ndelay_s: 0.1\n");
  auto variant = [&](const std::string& name, const std::string& phi, bool sampled) {
    std::string t = preset("paper-exp1");
    t.replace(t.find("  duration: 50\n"), 15,
              sampled ? "  duration: 5\n  sample_time: 0.05\n" : "  duration: 5\n");
    t.replace(t.find(phi_line), phi_line.size(), phi);
    return write_temp_file(name, t);
  };
  auto ise_sum = [](const testing::ProgramRun& r) {
    EXPECT_EQ(r.exit_status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    double sum = 0.0;
    for (const auto& [k, v] : j.at("ise").items()) sum += v.get<double>();
    EXPECT_GT(sum, 0.0);
    return sum;
  };
  const std::string from = "  phi: {from: " + robot.filename().string() + "}\n";
  const double from_file =
      ise_sum(run_formtune("simulate " + q(variant("delay-from.yaml", from, true)) + " --json"));
  const double stated = ise_sum(
      run_formtune("simulate " +
                   q(variant("delay-stated.yaml", phi_line + "  delay: 0.1\n", true)) + " --json"));
  const double none = ise_sum(
      run_formtune("simulate " + q(variant("delay-none.yaml", phi_line, true)) + " --json"));
  EXPECT_EQ(from_file, stated);
  EXPECT_NE(from_file, none);
  // robot.delay given in the scenario wins over the file's.
  const double overridden = ise_sum(run_formtune(
      "simulate " + q(variant("delay-zero.yaml", from + "  delay: 0\n", true)) + " --json"));
  EXPECT_EQ(overridden, none);
  // The continuous mode has no dead time: not applied, and said so.
  const auto continuous = run_formtune("simulate " + q(variant("delay-cont.yaml", from, false)));
  EXPECT_EQ(continuous.exit_status, 0) << continuous.err;
  EXPECT_NE(continuous.err.find(
                "robot.phi's robot file has a dead time of 0.1 s; the continuous mode has none"),
            std::string::npos)
      << continuous.err;
}

TEST(ControllerFileCliTest, BadControllerFilesExitTwoWithFileKeyAndExpectation) {
  const std::string good = controller_file_yaml(ControllerFile{CascadeConfig{}, 0.1});
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {replaced("cascade: pd-smcv", "cascade: pid"),
       "cascade: expected one of pd, pd-di, pd-smcv, smc, smc-smcv, smc-di, got 'pid'"},
      {replaced("  kV: [1.5, 1.5]\n", ""), "gains.kV: required key is missing (pd-smcv reads it)"},
      {replaced("  switch: sigmoid\n", ""),
       "gains.switch: required key is missing (pd-smcv reads it)"},
      {replaced("a: 0.2", "a: -1"), "a: expected a number > 0, got '-1'"},
      {replaced("a: 0.2", "a: 0.2\nrate: 3"),
       "rate: unknown key (expected one of: cascade, sample_time, a, phi_model, saturation, "
       "anti_windup, gains)"},
      {replaced("phi_model: [0.4072,", "phi_model: [0.4072, 1,"),
       "phi_model: expected a list of 6 numbers, got a list of 7"},
      {replaced("phi_model: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]",
                "phi_model: {from: no-such-robot.yaml}"),
       "phi_model.from: expected an identified-robot file, got 'no-such-robot.yaml': no such file"},
      {replaced("sample_time: 0.1", "sample_time: fast"),
       "sample_time: expected a number, got 'fast'"},
      {replaced("anti_windup: none", "anti_windup: conditional"),
       "anti_windup: expected saturation too (without it no command saturates), got conditional"},
      {replaced("  QD: [7, 7]", "  QD: [7, 0]"), "gains.QD[1]: expected a number > 0, got '0'"},
      {"cascade: [pd\n", "line 2, column 1: not valid YAML"},
  };
  int k = 0;
  for (const auto& [text, message] : cases) {
    const auto file = write_temp_file("bad-controller-" + std::to_string(k++) + ".yaml", text);
    const auto r = run_formtune("simulate paper-exp1 --controller-file " + q(file));
    EXPECT_EQ(r.exit_status, 2) << text;
    EXPECT_NE(r.err.find(file.string() + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos)
        << "expected: " << message << "\ngot: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

TEST(ControllerFileCliTest, ConflictsBetweenScenarioAndControllerFileExitTwo) {
  const auto controller = write_temp_file(
      "cf-controller.yaml", controller_file_yaml(ControllerFile{CascadeConfig{}, 0.1}));
  std::string base = preset("paper-exp1");
  auto scenario_with = [&](const std::string& name, const std::string& from,
                           const std::string& to) {
    std::string t = with_controller(base, "controller: {from: cf-controller.yaml}");
    if (!from.empty()) t.replace(t.find(from), from.size(), to);
    return write_temp_file(name, t);
  };
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"  a: 0.2", "  a: 0.25", "robot.a: expected 0.2, the a of the controller file"},
      {"  duration: 50", "  duration: 50\n  sample_time: 0.05",
       "simulation.sample_time: expected none or 0.1, the sample_time of the controller file"},
      {"  a: 0.2", "  a: 0.2\n  phi_model: [1, 1, 0, 1, 0, 1]",
       "robot.phi_model: expected no phi_model or the one of the controller file"},
      {"  a: 0.2", "  a: 0.2\n  saturation: {u_max: 1, w_max: 1}",
       "robot.saturation: expected no saturation or the one of the controller file"},
      {"controller: {from: cf-controller.yaml}", "controller: {from: cf-controller.yaml, name: pd}",
       "controller.name: unknown key (expected one of: from, anti_windup)"},
      {"controller: {from: cf-controller.yaml}", "controller: {from: missing.yaml}",
       "controller.from: expected a controller file, got 'missing.yaml': no such file"},
  };
  int k = 0;
  for (const auto& [from, to, message] : cases) {
    const auto file = scenario_with("cf-scenario-" + std::to_string(k++) + ".yaml", from, to);
    const auto r = run_formtune("simulate " + q(file));
    EXPECT_EQ(r.exit_status, 2) << to;
    EXPECT_NE(r.err.find(message), std::string::npos)
        << "expected: " << message << "\ngot: " << r.err;
  }
  // Agreeing values are fine, and a matching sample time too.
  const auto agreeing =
      scenario_with("cf-agree.yaml", "  duration: 50", "  duration: 50\n  sample_time: 0.1");
  EXPECT_EQ(run_formtune("simulate " + q(agreeing)).exit_status, 0);
}

TEST(ControllerFileCliTest, BadRobotFilesExitTwoWithFileKeyAndExpectation) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"std_error: [1, 1, 1, 1, 1, 1]\n", "phi: required key is missing"},
      {"phi: [1, 1, 1]\n", "phi: expected a list of 6 numbers, got a list of 3"},
      {"phi: [0, 1, 1, 1, 1, 1]\n", "phi: expected phi1 > 0, got '0'"},
      {"phi: [1, 1, 1, x, 1, 1]\n", "phi[3]: expected a number, got 'x'"},
      {"- 1\n- 2\n",
       "(top level): expected an identified-robot file (a mapping with phi), got a list of 2"},
  };
  int k = 0;
  for (const auto& [text, message] : cases) {
    const auto robot = write_temp_file("bad-robot-" + std::to_string(k) + ".yaml", text);
    std::string t = preset("paper-exp1");
    const std::string phi_line = "  phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]\n";
    t.replace(t.find(phi_line), phi_line.size(),
              "  phi: {from: " + robot.filename().string() + "}\n");
    const auto scenario = write_temp_file("bad-robot-scenario-" + std::to_string(k++) + ".yaml", t);
    const auto r = run_formtune("simulate " + q(scenario));
    EXPECT_EQ(r.exit_status, 2) << text;
    EXPECT_NE(r.err.find(robot.string() + ": " + message), std::string::npos)
        << "expected: " << message << "\ngot: " << r.err;
  }
  // A file name where {from: FILE} or 6 numbers belong.
  std::string t = preset("paper-exp1");
  const std::string phi_line = "  phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]\n";
  t.replace(t.find(phi_line), phi_line.size(), "  phi: myrobot.yaml\n");
  const auto file = write_temp_file("bad-robot-key.yaml", t);
  const auto r = run_formtune("simulate " + q(file));
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err, "formtune: " + file.string() +
                       ": robot.phi: expected a list of 6 numbers or {from: ROBOT_FILE}, got "
                       "'myrobot.yaml'\n");
}

}  // namespace
}  // namespace formtune
