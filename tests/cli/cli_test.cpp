// The program end to end (docs/formats.md §8): exit statuses, messages, JSON shapes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_helpers.hpp"
#include "formtune/models/presets.hpp"

namespace formtune {
namespace {

using ::testing::HasSubstr;
using testing::run_formtune;
using testing::write_temp_file;

std::string preset_with(const std::string& from, const std::string& to) {
  std::string text(find_scenario_preset("paper-exp1")->yaml);
  text.replace(text.find(from), from.size(), to);
  return text;
}

TEST(CliTest, SimulateJsonHasTheSpecKeys) {
  const auto r = run_formtune("simulate paper-exp1 --controller pd --json");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["controller"], "pd");
  EXPECT_EQ(j["mode"], "continuous");
  for (const char* key : {"ise", "iae", "itae"})
    for (const char* v : {"d1", "d2", "beta", "xc", "yc", "theta"})
      EXPECT_TRUE(j[key][v].is_number()) << key << v;
  EXPECT_TRUE(j["effort"].is_number());
  EXPECT_DOUBLE_EQ(j["final"]["t"].get<double>(), 50.0);
  EXPECT_EQ(j["final"]["q"].size(), 6u);
  EXPECT_EQ(j["final"]["robots"].size(), 3u);
  EXPECT_EQ(j["final"]["robots"][0].size(), 5u);
  EXPECT_GT(j["solver"]["steps"].get<long>(), 0);
  EXPECT_GT(j["solver"]["rhs_evaluations"].get<long>(), 0);
}

TEST(CliTest, SimulateTableAndTrace) {
  const auto trace = write_temp_file("trace.csv", "");
  const auto r =
      run_formtune("simulate paper-exp1 --trace '" + trace.string() + "' --trace-interval 1");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("ISE"));
  EXPECT_THAT(r.out, HasSubstr("pd-smcv, continuous mode"));
  const std::string csv = testing::read_text(trace);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 52);  // header + t = 0..50
  EXPECT_THAT(csv, ::testing::StartsWith("t,d1,d2,beta,xc,yc,theta,d1_d,"));
}

TEST(CliTest, ReproduceJsonHasAllTwelveRuns) {
  const auto r = run_formtune("reproduce --json");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* e : {"paper-exp1", "paper-exp2"})
    for (const char* c : {"pd", "pd-di", "pd-smcv", "smc", "smc-smcv", "smc-di"})
      EXPECT_TRUE(j["experiments"][e][c]["ise"]["xc"].is_number()) << e << " " << c;
}

TEST(CliTest, BadInputExitsTwoWithOneLine) {
  struct Case {
    std::string args, expected;
  };
  const auto bad_gain =
      write_temp_file("bad-gain.yaml", preset_with("    kV: 1.5", "    kV: [1, 2, 3]"));
  const auto bad_yaml = write_temp_file("bad-syntax.yaml", "robot: [1, 2\n");
  const std::vector<Case> cases = {
      {"simulate '" + bad_gain.string() + "'",
       bad_gain.string() +
           ": controller.gains.kV: expected a number or a list of 2 numbers, got a list of 3"},
      {"simulate '" + bad_yaml.string() + "'", "not valid YAML"},
      {"simulate does-not-exist.yaml", "no such file, and not a preset"},
      {"simulate paper-exp1 --controller pid", "--controller: expected one of"},
      {"simulate", "SCENARIO is required"},
      {"frobnicate", "frobnicate"},
  };
  for (const auto& c : cases) {
    const auto r = run_formtune(c.args);
    EXPECT_EQ(r.exit_status, 2) << c.args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.expected)) << c.args;
    EXPECT_EQ(r.out, "") << c.args;
  }
}

TEST(CliTest, CollinearStartExitsOneWithTimeAndReason) {
  std::string text = preset_with("  - {x: 10.5, y: 1.5,", "  - {x: 10.5, y: 0.5,");
  text.replace(text.find("  - {x: 9.5, y: 0.0,"), 20, "  - {x: 9.5, y: 0.5,");
  text.replace(text.find("  - {x: 11.5, y: -0.5,"), 22, "  - {x: 11.5, y: 0.5,");
  const auto file = write_temp_file("collinear.yaml", text);
  const auto r = run_formtune("simulate '" + file.string() + "'");
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_THAT(r.err, HasSubstr("t = 0 s: degenerate formation: collinear robots"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
}

TEST(CliTest, HelpExitsZero) {
  const auto r = run_formtune("--help");
  EXPECT_EQ(r.exit_status, 0);
  EXPECT_THAT(r.out, HasSubstr("simulate"));
}

}  // namespace
}  // namespace formtune
