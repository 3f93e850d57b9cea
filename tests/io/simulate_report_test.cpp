// `formtune simulate SCENARIO --report DIR [--controller a,b,…]`: the report
// of one scenario and several cascades — the ISE table with units, the
// figures with the expected number of series, the traces — and the
// messages of the trace options.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_helpers.hpp"
#include "formtune/plot/plot.hpp"
#include "formtune/simulation/reproduce_report.hpp"
#include "formtune/simulation/result_output.hpp"
#include "formtune/simulation/scenario_yaml.hpp"
#include "formtune/simulation/simulate_report.hpp"
#include "report_checks.hpp"

namespace formtune {
namespace {

namespace fs = std::filesystem;
using formtune::testing::read_bytes;
using formtune::testing::run_formtune;
using ::testing::HasSubstr;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("formtune-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

void expect_figure(const fs::path& dir, const std::string& stem, int series, const std::string& md) {
  const std::string svg = read_bytes(dir / "figures" / (stem + ".svg"));
  EXPECT_THAT(svg, ::testing::StartsWith("<?xml")) << stem;
  EXPECT_EQ(formtune::testing::svg_series(svg), series) << stem;
  const std::string png = read_bytes(dir / "figures" / (stem + ".png"));
  ASSERT_GT(png.size(), 1000u) << stem;
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << stem;
  EXPECT_THAT(md, HasSubstr("figures/" + stem + ".svg"));
}

TEST(SimulateReportTest, SeveralCascadesOnTheDisturbedExperiment) {
  ASSERT_TRUE(gnuplot_available()) << "gnuplot (gnuplot-nox) is needed: scripts/install-deps.sh installs it";
  const fs::path dir = fresh_dir("simulate-report");
  const Scenario scenario = load_scenario("paper-exp2");
  SimulateOptions options;
  options.record_trace = true;
  std::vector<SimulationResult> runs;
  for (const char* name : {"pd", "smc-smcv", "pd-smcv"}) runs.push_back(simulate(load_scenario("paper-exp2", name), options));
  write_simulate_report("paper-exp2", scenario, runs, dir, "formtune simulate paper-exp2 --report DIR");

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
  for (const auto& r : runs) EXPECT_TRUE(fs::exists(dir / "traces" / (r.controller + ".csv"))) << r.controller;
  const nlohmann::json json = nlohmann::json::parse(read_bytes(dir / "results.json"));
  EXPECT_EQ(json["scenario"], "paper-exp2");
  ASSERT_EQ(json["results"].size(), 3u);
  EXPECT_EQ(json["results"][1]["controller"], "smc-smcv");
  EXPECT_EQ(json["results"][1]["status"], "ok");
  EXPECT_EQ(json["results"][1]["ise"]["xc"].get<double>(), runs[1].metrics.ise(kXc));
  // The cascades keep their colours of the reproduce report.
  EXPECT_THAT(read_bytes(dir / "figures" / "errors.gp"), HasSubstr("lc rgb '" + cascade_color("smc-smcv") + "'"));
  fs::remove_all(dir);
}

TEST(SimulateReportTest, SettledIsWhenEveryErrorStaysBelowOneHundredth) {
  auto run = [](const std::vector<double>& xc_errors) {
    SimulationResult r;
    r.controller = "pd";
    for (std::size_t i = 0; i < xc_errors.size(); ++i) {
      TraceSample row;
      for (auto& robot : row.robots) robot.setZero();  // Eigen leaves them unset
      row.t_s = 0.5 * static_cast<double>(i);
      row.q_d(kXc) = xc_errors[i];
      row.q(kTheta) = 2 * M_PI - 0.001;  // wrapped: an error of 0.001 rad, not 2 pi
      r.trace.push_back(row);
    }
    return r;
  };
  // Below 0.01 from t = 2 on (the dip at t = 1 does not count: it comes back).
  EXPECT_THAT(simulate_report_table({run({0.5, 0.02, 0.005, 0.02, 0.001, 0.009})}), HasSubstr("| 2 |\n"));
  EXPECT_THAT(simulate_report_table({run({0.5, 0.001, 0.02})}), HasSubstr("| not settled |\n"));
  EXPECT_THAT(simulate_report_table({run({0.001, 0.001})}), HasSubstr("| 0 |\n"));
}

TEST(SimulateReportTest, TheProgramWritesItAndSaysWhere) {
  const fs::path dir = fresh_dir("simulate-report-cli");
  const auto r = run_formtune("simulate paper-exp1 --controller pd,smc-di --report '" + dir.string() + "'");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("formtune simulate paper-exp1 (preset): pd, continuous mode"));
  EXPECT_THAT(r.out, HasSubstr("formtune simulate paper-exp1 (preset): smc-di, continuous mode"));
  EXPECT_THAT(r.out, HasSubstr("wrote " + dir.string() + "/report.md"));
  const std::string md = read_bytes(dir / "report.md");
  EXPECT_THAT(md, HasSubstr("Generated by `formtune simulate paper-exp1 --report " + dir.string() +
                            " --controller pd,smc-di`"));
  expect_figure(dir, "errors", 6 * 2, md);  // no disturbance in paper-exp1
  // With --json, one object holds every run.
  const auto j = run_formtune("simulate paper-exp1 --controller all --json");
  ASSERT_EQ(j.exit_status, 0) << j.err;
  EXPECT_EQ(nlohmann::json::parse(j.out)["results"].size(), 6u);
  fs::remove_all(dir);
}

TEST(SimulateReportTest, TraceOptionsSayWhatTheyDo) {
  // One CSV holds one cascade.
  const auto several = run_formtune("simulate paper-exp1 --controller pd,smc --trace /dev/null");
  EXPECT_EQ(several.exit_status, 2);
  EXPECT_THAT(several.err, HasSubstr("--trace: writes the time series of one cascade; with several, use --report DIR"));
  // Sampled mode traces every sample: --trace-interval is ignored, and said so.
  std::string text = read_bytes(fs::path(FORMTUNE_SOURCE_DIR) / "models/presets/paper-exp1.yaml");
  ASSERT_NE(text.find("duration: 50"), std::string::npos);
  text.replace(text.find("duration: 50"), 12, "duration: 2\n  sample_time: 0.05");
  const fs::path sampled = formtune::testing::write_temp_file("sampled.yaml", text);
  const fs::path trace = fs::temp_directory_path() / ("formtune-sampled-trace-" + std::to_string(::getpid()) + ".csv");
  const auto s = run_formtune("simulate '" + sampled.string() + "' --trace '" + trace.string() + "' --trace-interval 0.5");
  EXPECT_EQ(s.exit_status, 0) << s.err;
  EXPECT_EQ(s.err,
            "formtune: warning: --trace-interval is ignored in sampled mode: the trace has one row per sample "
            "(Ts = 0.05 s) and one at the end\n");
  // 40 samples and the end, after the header.
  const std::string csv = read_bytes(trace);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 40 + 1);
  fs::remove(trace);
  const auto unused = run_formtune("simulate paper-exp1 --trace-interval 0.5");
  EXPECT_EQ(unused.exit_status, 0);
  EXPECT_EQ(unused.err, "formtune: warning: --trace-interval has no effect without --trace or --report\n");
}

}  // namespace
}  // namespace formtune
