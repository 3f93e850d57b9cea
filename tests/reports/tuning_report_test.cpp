// `formtune tune … --report DIR`: the report and each figure are
// produced, every figure is a valid SVG and PNG with the expected number of
// series (not pixels), and the history CSV reads back.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "formtune/reports/plot.hpp"
#include "formtune/formats/tuning_history.hpp"
#include "fixtures/test_scenarios.hpp"
#include "fixtures/report_checks.hpp"

namespace {

namespace fs = std::filesystem;
using formtune::testing::short_paper_yaml;
using formtune::testing::test_dir;
using formtune::testing::write_file;
using ::testing::HasSubstr;

int run(const fs::path& dir, const std::string& args) {
  return formtune::testing::run_program(dir, args).exit_status;
}

void expect_figure(const fs::path& stem, int series, const std::string& md) {
  SCOPED_TRACE(stem.string());
  const std::string svg = formtune::testing::read_bytes(stem.string() + ".svg");
  ASSERT_FALSE(svg.empty());
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_THAT(svg, HasSubstr("</svg>"));
  EXPECT_EQ(formtune::testing::svg_series(svg), series);
  const std::string png = formtune::testing::read_bytes(stem.string() + ".png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_TRUE(fs::exists(stem.string() + ".gp"));
  EXPECT_THAT(md, HasSubstr("figures/" + stem.filename().string() + ".svg"));
}

TEST(TuningReportTest, TwoCascadesTwoScenariosWriteEveryFigure) {
  if (!formtune::gnuplot_available()) GTEST_SKIP() << "gnuplot is not installed";
  const auto dir = test_dir("report");
  write_file(dir / "calm.yaml", short_paper_yaml(2.0, "pd-smcv"));
  write_file(dir / "hit.yaml",
             short_paper_yaml(2.0, "pd-smcv") + "disturbance: {time: 1, factor: 3}\n");
  write_file(dir / "t.yaml",
             "scenarios: [calm.yaml, {scenario: hit.yaml, weight: 2}]\n"
             "controller: [pd, pd-smcv]\n"
             "tune: {k1: {lower: 0.5, upper: 10}}\n"
             "optimizer: {algorithm: [GN_DIRECT_L, LN_BOBYQA], max_evaluations: 12, threads: 2}\n");
  const fs::path out = dir / "report";
  ASSERT_EQ(
      run(dir, "tune '" + (dir / "t.yaml").string() + "' --json --report '" + out.string() + "'"),
      0)
      << formtune::testing::read_bytes(dir / "err.txt");
  const auto json = nlohmann::json::parse(formtune::testing::read_bytes(dir / "out.txt"));
  EXPECT_EQ(nlohmann::json::parse(formtune::testing::read_bytes(out / "results.json"))["ranking"],
            json["ranking"]);

  const std::string md = formtune::testing::read_bytes(out / "report.md");
  EXPECT_THAT(md, HasSubstr("## Ranking"));
  EXPECT_THAT(md, HasSubstr("## pd-smcv — ok"));
  EXPECT_THAT(md, HasSubstr("| stage | algorithm | NLopt status |"));
  EXPECT_THAT(md, HasSubstr("```yaml\ngains:\n  k1: "));
  EXPECT_THAT(md, HasSubstr("| hit.yaml ×2 | initial |"));

  // Convergence: per cascade the evaluated costs, the initial cost, and per
  // stage that ran a best-cost line and a stage-start marker.
  int convergence = 0;
  for (const auto& r : json["results"]) {
    convergence += 1 + (r["cost"]["initial"].is_null() ? 0 : 1);
    for (const auto& st : r["stages"]) convergence += st["evaluations"].get<int>() > 0 ? 2 : 0;
  }
  EXPECT_GE(convergence, 2 * 4);
  expect_figure(out / "figures" / "convergence", convergence, md);
  // Error curves: six panels of initial and tuned; the disturbed scenario
  // has a marker per panel too.
  for (const char* c : {"pd", "pd-smcv"}) {
    expect_figure(out / "figures" / (std::string(c) + "-calm_yaml-errors"), 12, md);
    expect_figure(out / "figures" / (std::string(c) + "-hit_yaml-errors"), 18, md);
    EXPECT_TRUE(fs::exists(out / "traces" / (std::string(c) + "-hit_yaml-tuned.csv")));
  }
  // Ranking: initial and tuned cost per cascade (bars), and their values (labels).
  expect_figure(out / "figures" / "ranking", 4, md);
  // Bars from zero: a bar's length is its cost.
  EXPECT_THAT(formtune::testing::read_bytes(out / "figures" / "ranking.gp"),
              ::testing::HasSubstr("set yrange [0:*]"));
  fs::remove_all(dir);
}

TEST(TuningReportTest, OneCascadeHasNoRanking) {
  if (!formtune::gnuplot_available()) GTEST_SKIP() << "gnuplot is not installed";
  const auto dir = test_dir("report_one");
  write_file(dir / "s.yaml", short_paper_yaml(1.0, "pd-smcv"));
  write_file(dir / "t.yaml",
             "scenarios: [s.yaml]\ncontroller: pd-smcv\ntune: {kV: {per_component: true}}\n"
             "optimizer: {algorithm: LN_BOBYQA, max_evaluations: 8, threads: 1}\n");
  const fs::path out = dir / "out";
  ASSERT_EQ(run(dir, "tune '" + (dir / "t.yaml").string() + "' --report '" + out.string() + "'"), 0)
      << formtune::testing::read_bytes(dir / "err.txt");
  const std::string md = formtune::testing::read_bytes(out / "report.md");
  EXPECT_THAT(md, ::testing::Not(HasSubstr("## Ranking")));
  EXPECT_FALSE(fs::exists(out / "figures" / "ranking.svg"));
  EXPECT_THAT(md, HasSubstr("kV: ["));
  expect_figure(out / "figures" / "convergence", 4, md);  // evaluated, initial, 1 stage + marker
  expect_figure(out / "figures" / "pd-smcv-s_yaml-errors", 12, md);
  // The terminal report still goes to stdout.
  EXPECT_THAT(formtune::testing::read_bytes(dir / "out.txt"),
              HasSubstr("tuned gains (paste under controller.gains"));
  fs::remove_all(dir);
}

TEST(TuningReportTest, ReadsTheHistoryCsvByItsHeader) {
  const auto dir = test_dir("report_history");
  write_file(dir / "h.csv",
             "controller,evaluation,stage,algorithm,k1,kV_u,kV_w,cost,ok,steps,seconds,failure\n"
             "pd-smcv,0,0,initial,,,,0.84,1,100,0.01,\n"
             "pd-smcv,1,0,start,1.5,2,2,0.5,1,100,0.01,\n"
             "pd-smcv,2,1,GN_DIRECT_L,20,2,2,628,0,9000,0.5,\"integrator_failure: paper-exp2: too "
             "much work, \"\"N\"\" steps\"\n"
             "pd-smcv,3,1,GN_DIRECT_L,3,2,");  // cut short by a killed run
  const auto h = formtune::read_tuning_history(dir / "h.csv");
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h[0].algorithm, "initial");
  EXPECT_FALSE(h[0].has_values);
  EXPECT_TRUE(h[1].has_values);
  EXPECT_DOUBLE_EQ(h[1].cost, 0.5);
  EXPECT_EQ(h[2].stage, 1);
  EXPECT_FALSE(h[2].ok);
  EXPECT_DOUBLE_EQ(h[2].cost, 628.0);
  write_file(dir / "bad.csv", "a,b\n1,2\n");
  EXPECT_THROW(formtune::read_tuning_history(dir / "bad.csv"), std::exception);
  fs::remove_all(dir);
}

}  // namespace
