// The report of one scenario and several cascades (`formtune simulate
// SCENARIO --report DIR`) as the library writes it: the ISE table with units,
// the figures with the expected number of series, the traces. The program's
// side (tests/cli/simulate_report_cli_test.cpp) needs the built program.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_helpers.hpp"
#include "formtune/reports/plot.hpp"
#include "formtune/reports/reproduce_report.hpp"
#include "formtune/formats/result_output.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/reports/simulate_report.hpp"
#include "fixtures/report_checks.hpp"

namespace formtune {
namespace {

namespace fs = std::filesystem;
using formtune::testing::expect_figure;
using formtune::testing::read_bytes;
using ::testing::HasSubstr;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("formtune-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

TEST(SimulateReportTest, SeveralCascadesOnTheDisturbedExperiment) {
  ASSERT_TRUE(gnuplot_available())
      << "gnuplot (gnuplot-nox) is needed: scripts/install-deps.sh installs it";
  const fs::path dir = fresh_dir("simulate-report");
  const Scenario scenario = load_scenario("paper-exp2");
  SimulateOptions options;
  options.record_trace = true;
  std::vector<SimulationResult> runs;
  for (const char* name : {"pd", "smc-smcv", "pd-smcv"})
    runs.push_back(simulate(load_scenario("paper-exp2", name), options));
  ReportDirectory report_dir(dir);
  write_simulate_report("paper-exp2", scenario, runs, report_dir,
                        "formtune simulate paper-exp2 --report DIR");

  const std::string md = read_bytes(dir / "report.md");
  EXPECT_THAT(md, HasSubstr("# Simulation report: paper-exp2"));
  EXPECT_THAT(md, HasSubstr("disturbance from t = 50 s (plant phi × 15)"));
  EXPECT_THAT(md, HasSubstr("| ISE d1 [m² s] |"));
  EXPECT_THAT(md, HasSubstr("| ISE theta [rad² s] |"));
  EXPECT_THAT(md, HasSubstr("| settled [s] |"));
  for (const auto& r : runs) {
    std::ostringstream row;
    row << "| " << r.controller << " | ok |";
    for (int k = 0; k < 6; ++k) row << " " << format_number(r.metrics.ise(k)) << " |";
    row << " " << format_number(r.metrics.ise.sum()) << " |";
    EXPECT_THAT(md, HasSubstr(row.str()));
  }
  EXPECT_THAT(md, HasSubstr("Ranked by the sum of the six ISE"));
  // Per panel: three cascades and the disturbance marker; the centroid figure
  // has the reference and the three paths.
  expect_figure(dir, "errors", 6 * 4, md);
  expect_figure(dir, "centroid", 4, md);
  expect_figure(dir, "commands", 6 * 4, md);
  for (const auto& r : runs)
    EXPECT_TRUE(fs::exists(dir / "traces" / (r.controller + ".csv"))) << r.controller;
  const nlohmann::json json = nlohmann::json::parse(read_bytes(dir / "results.json"));
  EXPECT_EQ(json["scenario"], "paper-exp2");
  ASSERT_EQ(json["results"].size(), 3u);
  EXPECT_EQ(json["results"][1]["controller"], "smc-smcv");
  EXPECT_EQ(json["results"][1]["status"], "ok");
  EXPECT_EQ(json["results"][1]["ise"]["xc"].get<double>(), runs[1].metrics.ise(kXc));
  // The cascades keep their colours of the reproduce report.
  EXPECT_THAT(read_bytes(dir / "figures" / "errors.gp"),
              HasSubstr("lc rgb '" + cascade_color("smc-smcv") + "'"));
  fs::remove_all(dir);
}

TEST(SimulateReportTest, SettledIsWhenEveryErrorStaysBelowOneHundredth) {
  auto run = [](const std::vector<double>& xc_errors) {
    SimulationResult r;
    r.controller = "pd";
    for (std::size_t i = 0; i < xc_errors.size(); ++i) {
      TraceSample row;
      row.robots.assign(3, RobotState::Zero());
      row.q = row.q_d = row.U_c = row.U_ref = Eigen::VectorXd::Zero(6);
      row.t_s = 0.5 * static_cast<double>(i);
      row.q_d(kXc) = xc_errors[i];
      row.q(kTheta) = 2 * M_PI - 0.001;  // wrapped: an error of 0.001 rad, not 2 pi
      r.trace.push_back(row);
    }
    return r;
  };
  // Below 0.01 from t = 2 on (the dip at t = 1 does not count: it comes back).
  EXPECT_THAT(simulate_report_table({run({0.5, 0.02, 0.005, 0.02, 0.001, 0.009})}),
              HasSubstr("| 2 |\n"));
  EXPECT_THAT(simulate_report_table({run({0.5, 0.001, 0.02})}), HasSubstr("| not settled |\n"));
  EXPECT_THAT(simulate_report_table({run({0.001, 0.001})}), HasSubstr("| 0 |\n"));
}

}  // namespace
}  // namespace formtune
