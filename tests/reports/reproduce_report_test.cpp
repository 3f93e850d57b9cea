// The reproduce report: the committed reports/paper/tables.md is
// what the code computes now; every figure is produced, is a valid file of its
// type and holds the expected number of series.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "formtune/reports/plot.hpp"
#include "formtune/reports/reproduce_report.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "fixtures/report_checks.hpp"

namespace formtune {
namespace {

namespace fs = std::filesystem;

std::vector<ExperimentRun> study(bool trace) {
  std::vector<std::pair<std::string, Scenario>> experiments;
  for (const auto& e : paper_experiments())
    experiments.emplace_back(e.preset, load_scenario(e.preset));
  SimulateOptions options;
  options.record_trace = trace;
  return run_study(experiments, options, 2);
}

TEST(ReproduceReportTest, CommittedTablesAreWhatTheCodeComputes) {
  const std::string committed =
      formtune::testing::read_bytes(fs::path(FORMTUNE_SOURCE_DIR) / "reports/paper/tables.md");
  ASSERT_FALSE(committed.empty())
      << "reports/paper/tables.md is missing: run scripts/reproduce-report.sh";
  EXPECT_THAT(committed, ::testing::HasSubstr(ise_tables_markdown(study(false))))
      << "the committed tables are stale: run scripts/reproduce-report.sh and commit reports/paper";
}

TEST(ReproduceReportTest, WritesEveryFileAndFigure) {
  ASSERT_TRUE(gnuplot_available())
      << "gnuplot (gnuplot-nox) is needed: scripts/install-deps.sh installs it";
  const fs::path dir =
      fs::temp_directory_path() / ("formtune-report-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ReportDirectory report_dir(dir);
  write_reproduce_report(study(true), report_dir);
  const std::string md = formtune::testing::read_bytes(dir / "report.md");
  EXPECT_THAT(md, ::testing::HasSubstr("### Table 1"));
  EXPECT_THAT(md,
              ::testing::HasSubstr("the cascades without dynamic compensation (PD, SMC) worst"));
  EXPECT_FALSE(
      nlohmann::json::parse(formtune::testing::read_bytes(dir / "results.json"))["experiments"]
          .empty());
  // series per figure: 6 cascades (+1 disturbance marker in exp2) per panel × panels; the
  // centroid figure has the reference and the 6 cascades.
  const std::vector<std::pair<std::string, int>> figures = {
      {"paper-exp1-errors", 36},  {"paper-exp2-errors", 42},   {"paper-exp1-centroid", 7},
      {"paper-exp2-centroid", 7}, {"paper-exp1-commands", 36}, {"paper-exp2-commands", 42}};
  for (const auto& [stem, series] : figures) {
    const std::string svg = formtune::testing::read_bytes(dir / "figures" / (stem + ".svg"));
    EXPECT_THAT(svg, ::testing::StartsWith("<?xml")) << stem;
    EXPECT_THAT(svg, ::testing::HasSubstr("</svg>")) << stem;
    EXPECT_EQ(formtune::testing::svg_series(svg), series) << stem;
    const std::string png = formtune::testing::read_bytes(dir / "figures" / (stem + ".png"));
    ASSERT_GT(png.size(), 1000u) << stem;
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << stem;
    EXPECT_THAT(md, ::testing::HasSubstr("figures/" + stem + ".svg"));
  }
  EXPECT_TRUE(fs::exists(dir / "traces" / "paper-exp2-smc-di.csv"));
  fs::remove_all(dir);
}

TEST(PlotTest, GnuplotFailureIsARunFailureNotACrash) {
  Figure fig;
  fig.title = "bad";
  PlotPanel panel;
  PlotSeries bad;
  bad.title = "s";
  bad.x = bad.y = {0, 1};
  bad.style = "no-such-style";
  panel.series.push_back(bad);
  fig.panels.push_back(panel);
  const fs::path stem =
      fs::temp_directory_path() / ("formtune-badplot-" + std::to_string(::getpid()));
  EXPECT_THROW(render_figure(fig, stem), RunFailure);
}

}  // namespace
}  // namespace formtune
