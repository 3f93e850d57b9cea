// `formtune gradient` through the program: the JSON with --check (entries
// named as in the history header, finite differences that agree), the
// table, and the refusal of costs that have no gradient (exit 2, one line).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "fixtures/test_scenarios.hpp"

namespace {

using formtune::testing::ProgramRun;
using formtune::testing::short_paper_yaml;
using formtune::testing::test_dir;
using formtune::testing::write_file;
using ::testing::HasSubstr;
constexpr auto run = &formtune::testing::run_program;

const char* kTuning =
    "scenarios: [a.yaml, {scenario: b.yaml, weight: 2}]\ncontroller: [pd-smcv, pd]\n"
    "tune: {k1: {lower: 0.1, upper: 20}, kV: {lower: 0.05, upper: 10, per_component: true}}\n"
    "optimizer: {threads: 2}\n";

std::filesystem::path setup(const std::string& name, const std::string& tuning) {
  const auto dir = test_dir(name);
  write_file(dir / "a.yaml", short_paper_yaml(5.0, "pd-smcv"));
  // Sampled with a switch wide enough not to chatter (docs/model.md §5.6):
  // a chattering discrete loop's cost is rough, and no difference quotient
  // agrees with its (exact, huge) derivative.
  std::string b = short_paper_yaml(4.0, "pd-smcv", 0.05);
  b.replace(b.find("controller: {name: pd-smcv}"), 27,
            "controller: {name: pd-smcv, gains: {switch_width: 0.5}}");
  write_file(dir / "b.yaml", b);
  write_file(dir / "t.yaml", tuning);
  return dir;
}

TEST(GradientCli, JsonWithCheckNamesTheValuesAsTheHistoryDoes) {
  const auto dir = setup("gradient_json", kTuning);
  const ProgramRun r = run(dir, "gradient '" + (dir / "t.yaml").string() + "' --json --check");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["results"].size(), 2u);
  const auto& smcv = j["results"][0];
  EXPECT_EQ(smcv["controller"], "pd-smcv");
  EXPECT_GT(smcv["cost"].get<double>(), 0.0);
  for (const char* name : {"k1", "kV_u", "kV_w"}) {
    ASSERT_TRUE(smcv["gradient"].contains(name)) << name;
    const double g = smcv["gradient"][name], fd = smcv["check"]["gradient"][name];
    EXPECT_NEAR(g, fd, 1e-4 * std::abs(fd)) << name;
    EXPECT_LT(smcv["check"]["relative_difference"][name].get<double>(), 1e-4) << name;
  }
  EXPECT_EQ(smcv["gradient"].size(), 3u);
  // pd tunes k1 only (it reads no kV).
  const auto& pd = j["results"][1];
  EXPECT_EQ(pd["controller"], "pd");
  EXPECT_EQ(pd["gradient"].size(), 1u);
  EXPECT_TRUE(pd["gradient"].contains("k1"));
  // Without --check there is no "check".
  const ProgramRun plain = run(dir, "gradient '" + (dir / "t.yaml").string() + "' --json");
  ASSERT_EQ(plain.exit_status, 0) << plain.err;
  const auto p = nlohmann::json::parse(plain.out);
  EXPECT_FALSE(p["results"][0].contains("check"));
  EXPECT_EQ(p["results"][0]["gradient"], smcv["gradient"]);
  EXPECT_EQ(p["results"][0]["cost"], smcv["cost"]);
}

TEST(GradientCli, PrintsATable) {
  const auto dir = setup("gradient_table", kTuning);
  const ProgramRun r = run(dir, "gradient '" + (dir / "t.yaml").string() + "'");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("pd-smcv  cost "));
  EXPECT_THAT(r.out, HasSubstr("kV_w"));
}

struct Refused {
  const char* name;
  const char* change_from;
  const char* change_to;
  const char* message;
};

class GradientRefusal : public ::testing::TestWithParam<Refused> {};

TEST_P(GradientRefusal, IsExitTwoWithOneLineSayingWhy) {
  const Refused& c = GetParam();
  std::string tuning = kTuning;
  tuning.replace(tuning.find(c.change_from), std::string(c.change_from).size(), c.change_to);
  const auto dir = setup(std::string("gradient_refused_") + c.name, tuning);
  const ProgramRun r = run(dir, "gradient '" + (dir / "t.yaml").string() + "' --json");
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr(c.message));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(r.out.empty());
}

INSTANTIATE_TEST_SUITE_P(
    Messages, GradientRefusal,
    ::testing::Values(
        Refused{"max", "optimizer: {threads: 2}",
                "objective: {aggregate: max}\noptimizer: {threads: 2}",
                "t.yaml: the cost has no gradient: objective.aggregate: max is not differentiable"},
        Refused{"robust_max", "optimizer: {threads: 2}",
                "robust: {samples: 2, aggregate: max}\noptimizer: {threads: 2}",
                "robust.aggregate: max is not differentiable"},
        Refused{"gradient_chain_on_max", "optimizer: {threads: 2}",
                "objective: {aggregate: max}\noptimizer: {threads: 2, algorithm: [GN_DIRECT_L, "
                "LD_MMA]}",
                "optimizer.algorithm: LD_MMA needs the gradient of the cost"}),
    [](const ::testing::TestParamInfo<Refused>& info) { return std::string(info.param.name); });

TEST(GradientCli, RefusesTheSatSwitchAndTuneRefusesAGradientChainOnIt) {
  const auto dir = setup("gradient_sat", kTuning);
  std::string a = short_paper_yaml(5.0, "pd-smcv");
  a.replace(a.find("controller: {name: pd-smcv}"), 27,
            "controller: {name: pd-smcv, gains: {switch: sat}}");
  write_file(dir / "a.yaml", a);
  const ProgramRun r = run(dir, "gradient '" + (dir / "t.yaml").string() + "'");
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("controller.gains.switch: sat has kinks"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  std::string t = kTuning;
  t.replace(t.find("optimizer: {threads: 2}"), 23, "optimizer: {threads: 2, algorithm: LD_SLSQP}");
  write_file(dir / "t.yaml", t);
  const ProgramRun tune = run(
      dir, "tune '" + (dir / "t.yaml").string() + "' --history '" + (dir / "h.csv").string() + "'");
  EXPECT_EQ(tune.exit_status, 2) << tune.err;
  EXPECT_THAT(tune.err, HasSubstr("optimizer.algorithm: LD_SLSQP needs the gradient of the cost"));
  EXPECT_EQ(std::count(tune.err.begin(), tune.err.end(), '\n'), 1) << tune.err;
}

TEST(GradientCli, TuneRunsAGradientChainAndCountsTheGradients) {
  std::string t = kTuning;
  t.replace(t.find("controller: [pd-smcv, pd]"), 25, "controller: pd-smcv");
  t.replace(t.find("optimizer: {threads: 2}"), 23,
            "optimizer: {threads: 2, algorithm: [LD_SLSQP], max_evaluations: 40}");
  const auto dir = setup("gradient_tune", t);
  const ProgramRun r = run(dir, "tune '" + (dir / "t.yaml").string() + "' --json --history '" +
                                    (dir / "h.csv").string() + "'");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& res = j["results"][0];
  EXPECT_EQ(res["stages"][0]["algorithm"], "LD_SLSQP");
  EXPECT_GT(res["gradient_evaluations"].get<int>(), 0);
  EXPECT_LT(res["cost"]["final"].get<double>(), res["cost"]["initial"].get<double>());
  // Resumed from its history: every evaluation replays (the gradients are
  // computed again, deterministically), so the same path and the same result.
  const ProgramRun resumed =
      run(dir, "tune '" + (dir / "t.yaml").string() + "' --json --resume '" +
                   (dir / "h.csv").string() + "' --history '" + (dir / "h2.csv").string() + "'");
  ASSERT_EQ(resumed.exit_status, 0) << resumed.err;
  const auto again = nlohmann::json::parse(resumed.out)["results"][0];
  EXPECT_EQ(again["cost"], res["cost"]);
  EXPECT_EQ(again["gains"], res["gains"]);
  EXPECT_EQ(again["evaluations"], res["evaluations"]);
}

}  // namespace
