// The identification report (`formtune identify --report DIR`): the
// report and every figure are produced, each figure is a valid SVG holding the
// expected number of series and a PNG; the simulated series are the fit's own;
// unidentifiable parameters are flagged. Short synthetic logs keep it fast.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "formtune/formats/identification_json.hpp"
#include "formtune/reports/identification_report.hpp"
#include "formtune/reports/plot.hpp"
#include "formtune/models/errors.hpp"
#include "fixtures/test_logs.hpp"
#include "fixtures/report_checks.hpp"

namespace formtune::identification {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::make_log;
using ::testing::Not;
using ::testing::StartsWith;

const Phi kPaper = (Phi() << 0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865).finished();

fs::path temp_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("formtune-idreport-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(dir);
  return dir;
}

void expect_figure(const fs::path& dir, const std::string& stem, int series) {
  const std::string svg = formtune::testing::read_bytes(dir / "figures" / (stem + ".svg"));
  EXPECT_THAT(svg, StartsWith("<?xml")) << stem;
  EXPECT_THAT(svg, HasSubstr("</svg>")) << stem;
  EXPECT_EQ(formtune::testing::svg_series(svg), series) << stem;
  const std::string png = formtune::testing::read_bytes(dir / "figures" / (stem + ".png"));
  ASSERT_GT(png.size(), 1000u) << stem;
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << stem;
  EXPECT_TRUE(fs::exists(dir / "figures" / (stem + ".gp"))) << stem;
}

TEST(IdentificationReportTest, WritesTablesAndEveryFigureForFittingAndValidationLogs) {
  ASSERT_TRUE(gnuplot_available())
      << "gnuplot (gnuplot-nox) is needed: scripts/install-deps.sh installs it";
  const std::vector<IdentificationLog> logs = {make_log(kPaper, 0.01, 3, Signal::kPrbs, 20.0),
                                               make_log(kPaper, 0.01, 4, Signal::kChirp, 20.0)};
  const std::vector<IdentificationLog> validation = {
      make_log(kPaper, 0.01, 5, Signal::kSteps, 15.0)};
  const IdentificationReport report = identify(logs, validation, IdentificationSettings{});
  ASSERT_EQ(report.fit.logs.size(), 2u);
  ASSERT_TRUE(report.validation);
  ASSERT_EQ(report.validation->logs.size(), 1u);

  const fs::path dir = temp_dir("full");
  IdentificationReportOptions options;
  options.command =
      "formtune identify synthetic-3.csv synthetic-4.csv --validate synthetic-5.csv --report DIR";
  options.robot_file = "robot.yaml";
  options.max_plot_points = 400;  // 20 s at 50 Hz: every third sample drawn
  ReportDirectory report_dir(dir);
  write_identification_report(report, options, report_dir);

  const std::string md = formtune::testing::read_bytes(dir / "report.md");
  EXPECT_THAT(md, StartsWith("# Identification report"));
  EXPECT_THAT(md, HasSubstr(options.command));
  EXPECT_THAT(md, HasSubstr("| parameter | unit | estimate | std error | 95% interval |"));
  for (int i = 0; i < 6; ++i)
    EXPECT_THAT(md, HasSubstr("| " + std::string(kPhiNames[i]) + " | ")) << i;
  EXPECT_THAT(md, HasSubstr("The data determine every free parameter"));
  EXPECT_THAT(md, HasSubstr("| validation | synthetic-5.csv | 751 |"));
  EXPECT_THAT(md, HasSubstr("**all fitting logs**"));
  EXPECT_THAT(md, HasSubstr("### Validation data"));
  EXPECT_THAT(md, Not(HasSubstr("nan")));

  // Per log: u and w panels, measured and simulated each. Residuals: per channel
  // one series per log against time, and a histogram with the noise density.
  // The figure's one legend is drawn with its first panel, which holds an
  // empty series for each title first seen in a later one (src/reports/plot.hpp):
  // the residual density and the two noise densities (+3), and the four
  // residual-by-command cross-correlations of the adequacy figure (+4).
  const std::vector<std::pair<std::string, int>> figures = {
      {"fit-1-synthetic-3", 4},          {"fit-2-synthetic-4", 4},
      {"fit-residuals", 2 * 2 + 4 + 3},  {"fit-adequacy", 4 + 6 + 4},
      {"validation-1-synthetic-5", 4},   {"validation-residuals", 2 * 1 + 4 + 3},
      {"validation-adequacy", 4 + 6 + 4}};
  std::vector<std::string> stems;
  for (const auto& [stem, series] : figures) {
    stems.push_back(stem);
    expect_figure(dir, stem, series);
    EXPECT_THAT(md, HasSubstr("](figures/" + stem + ".svg)")) << stem;
  }
  EXPECT_EQ(identification_figure_stems(report), stems);

  // Every sample, not the thinned plot data, is in fits/*.csv.
  const std::string csv = formtune::testing::read_bytes(dir / "fits" / "fit-1-synthetic-3.csv");
  EXPECT_THAT(csv, HasSubstr("\nt,u_ref,w_ref,u,w,u_sim,w_sim\n"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 2 + static_cast<long>(logs[0].size()));
  EXPECT_EQ(nlohmann::json::parse(formtune::testing::read_bytes(dir / "identification.json")),
            identification_json(report, "robot.yaml"));
  fs::remove_all(dir);
}

TEST(IdentificationReportTest, SimulatedSeriesAreTheFitsOwn) {
  const std::vector<IdentificationLog> logs = {make_log(kPaper, 0.01, 6, Signal::kPrbs, 20.0)};
  const std::vector<IdentificationLog> validation = {
      make_log(kPaper, 0.01, 7, Signal::kChirp, 20.0)};
  const IdentificationReport report = identify(logs, validation, IdentificationSettings{});
  for (const FitQuality* q : {&report.fit, &*report.validation}) {
    ASSERT_EQ(q->logs.size(), 1u);
    const LogFit& f = q->logs[0];
    const IdentificationLog& log = q == &report.fit ? logs[0] : validation[0];
    ASSERT_EQ(f.t_s, log.t);
    ASSERT_EQ(f.u_measured, log.u);
    ASSERT_EQ(f.w_ref, log.w_ref);
    // The statistics of the whole set are those of its series.
    double su = 0.0, sw = 0.0;
    for (std::size_t k = 0; k < log.size(); ++k) {
      su += std::pow(f.u_simulated[k] - log.u[k], 2);
      sw += std::pow(f.w_simulated[k] - log.w[k], 2);
    }
    EXPECT_NEAR(std::sqrt(su / log.size()), q->u.rms, 1e-12);
    EXPECT_NEAR(std::sqrt(sw / log.size()), q->w.rms, 1e-12);
    EXPECT_DOUBLE_EQ(f.u.rms, q->u.rms);
    // The fit's RK4 from the fitted initial state: halving its substeps changes
    // nothing at this tolerance (the series are not a second, coarser model).
    const auto sim = simulate_log(report.phi, log, f.initial_state, 0.005);
    for (std::size_t k = 0; k < log.size(); k += 97) {
      EXPECT_NEAR(sim[k](0), f.u_simulated[k], 1e-6) << k;
      EXPECT_NEAR(sim[k](1), f.w_simulated[k], 1e-6) << k;
    }
    // The noise is white with the logs' 0.01: the residual rms is about that.
    EXPECT_NEAR(q->u.rms, 0.01, 0.002);
    EXPECT_NEAR(q->w.rms, 0.01, 0.002);
  }
}

TEST(IdentificationReportTest, FlagsUnidentifiableParametersAndSaysWhenNoValidationWasGiven) {
  ASSERT_TRUE(gnuplot_available());
  // One constant command: no turning, so the w channel's parameters are hidden.
  ExcitationSettings o;
  o.signal = Signal::kSteps;
  o.duration_s = 20.0;
  o.hold_s = 1000.0;
  o.w_max = 1e-12;
  o.noise_u = o.noise_w = 0.01;
  IdentificationLog straight = excite(kPaper, make_commands(o), o);
  straight.source = "straight run.csv";
  const IdentificationReport report = identify({straight}, {}, IdentificationSettings{});
  ASSERT_FALSE(report.unidentifiable.empty());

  const fs::path dir = temp_dir("straight");
  ReportDirectory report_dir(dir);
  write_identification_report(report, {}, report_dir);
  const std::string md = formtune::testing::read_bytes(dir / "report.md");
  EXPECT_THAT(md, HasSubstr("Flagged unidentifiable: "));
  EXPECT_THAT(md, HasSubstr("**unidentifiable** (held at its start value)"));
  for (const auto& [name, why] : report.reasons)
    EXPECT_THAT(md, HasSubstr("- " + name + ": " + why));
  EXPECT_THAT(md, HasSubstr("No validation logs"));
  EXPECT_THAT(md, Not(HasSubstr("nan")));
  EXPECT_EQ(identification_figure_stems(report),
            (std::vector<std::string>{"fit-1-straight_run", "fit-residuals", "fit-adequacy"}));
  expect_figure(dir, "fit-1-straight_run", 4);
  expect_figure(dir, "fit-residuals", 2 + 4 + 3);  // + the legend's empty series, as above
  EXPECT_FALSE(fs::exists(dir / "figures" / "validation-residuals.svg"));
  fs::remove_all(dir);
}

TEST(IdentificationReportTest, UnwritableDirectoryIsAnInputError) {
  const std::vector<IdentificationLog> logs = {make_log(kPaper, 0.01, 9, Signal::kPrbs, 10.0)};
  IdentificationSettings io;
  io.method = Method::kEquationError;
  const IdentificationReport report = identify(logs, {}, io);
  const fs::path file = temp_dir("file");
  std::ofstream(file) << "not a directory\n";
  EXPECT_THROW(
      {
        ReportDirectory report_dir(file / "report");
        write_identification_report(report, {}, report_dir);
      },
      InputError);
  IdentificationReportOptions bad;
  bad.histogram_bins = 1;
  ReportDirectory bad_dir(temp_dir("bad"));
  EXPECT_THAT([&] { write_identification_report(report, bad, bad_dir); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("histogram_bins must be > 1, got 1")));
  fs::remove(file);
}

}  // namespace
}  // namespace formtune::identification
