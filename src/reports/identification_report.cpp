#include "formtune/reports/identification_report.hpp"

#include "formtune/formats/atomic_file.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <iomanip>
#include <sstream>

#include "formtune/formats/identification_json.hpp"
#include "formtune/reports/detail/identification_figures.hpp"
#include "formtune/reports/detail/report_text.hpp"
#include "formtune/reports/plot.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/reports/report_directory.hpp"

namespace formtune {

namespace {

using identification::ChannelFit;
using identification::FitQuality;
using identification::IdentificationReport;
using identification::LogFit;

/// Units of phi1 … phi6 (docs/model.md §1).
constexpr std::array<const char*, 6> kPhiUnits = {"s", "s", "s·m/rad²", "–", "s/m", "–"};

using detail::num;  // the tables' numbers, as the figures' titles write them
using detail::pct;

/// A Markdown table cell: '|' escaped.
std::string cell(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string log_name(const std::string& source) {
  std::string stem = std::filesystem::path(source).stem().string();
  for (char& c : stem)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return stem.empty() ? std::string("log") : stem;
}

std::string log_stem(const std::string& set, std::size_t index, const LogFit& log) {
  return set + "-" + std::to_string(index + 1) + "-" + log_name(log.source);
}

bool flagged(const IdentificationReport& r, int i) {
  return std::find(r.unidentifiable.begin(), r.unidentifiable.end(), kPhiNames[i]) !=
         r.unidentifiable.end();
}

void write_parameter_table(std::ostream& md, const IdentificationReport& r) {
  md << "| parameter | unit | estimate | std error | 95% interval | equation-error start | status "
        "|\n"
     << "|---|---|---:|---:|---|---:|---|\n";
  for (int i = 0; i < 6; ++i) {
    md << "| " << kPhiNames[i] << " | " << kPhiUnits[i] << " | " << num(r.phi[i]) << " | ";
    std::string status = "determined";
    if (r.fixed[i]) {
      md << "– | – | ";
      status = "fixed (--fix)";
    } else if (r.std_error[i]) {
      md << num(*r.std_error[i], 3) << " | [" << num(r.ci95[i]->first) << ", "
         << num(r.ci95[i]->second) << "] | ";
      if (flagged(r, i)) status = "**barely determined** (estimated, interval wide)";
    } else {
      md << "– | – | ";
      status = "**unidentifiable** (held at its start value)";
    }
    md << num(r.equation_error_phi[i]) << " | " << status << " |\n";
  }
  md << "\n";
  if (r.unidentifiable.empty()) {
    md << "The data determine every free parameter (no rank deficiency; every 95% half-width "
          "is below max(|phi_i|, "
       << num(identification::kPracticalScale) << ")).\n\n";
  } else {
    md << "Flagged unidentifiable: ";
    for (std::size_t k = 0; k < r.unidentifiable.size(); ++k)
      md << (k ? ", " : "") << r.unidentifiable[k];
    md << ". Why:\n\n";
    for (const auto& [name, why] : r.reasons) md << "- " << name << ": " << why << "\n";
    md << "\n";
  }
}

void write_correlation_table(std::ostream& md, const IdentificationReport& r) {
  md << "| |";
  for (const char* n : kPhiNames) md << " " << n << " |";
  md << "\n|---|";
  for (int k = 0; k < 6; ++k) md << "---:|";
  md << "\n";
  for (int i = 0; i < 6; ++i) {
    md << "| " << kPhiNames[i] << " |";
    for (int k = 0; k < 6; ++k) {
      if (r.correlation[i][k]) {
        std::ostringstream c;
        c << std::fixed << std::setprecision(3) << *r.correlation[i][k];
        md << " " << c.str() << " |";
      } else {
        md << " – |";
      }
    }
    md << "\n";
  }
  md << "\n";
}

void write_fit_row(std::ostream& md, const std::string& set, const std::string& log,
                   std::size_t samples, const ChannelFit& u, const ChannelFit& w) {
  md << "| " << set << " | " << cell(log) << " | " << samples << " | " << pct(u.nrmse_pct) << " | "
     << pct(w.nrmse_pct) << " | " << num(u.rms, 3) << " | " << num(u.mean, 2) << " | "
     << num(u.max_abs, 3) << " | " << num(w.rms, 3) << " | " << num(w.mean, 2) << " | "
     << num(w.max_abs, 3) << " | " << u.outliers << " / " << w.outliers << " |\n";
}

void write_fit_table(std::ostream& md, const IdentificationReport& r) {
  md << "| data | log | samples | u NRMSE | w NRMSE | u rms [m/s] | u mean [m/s] | u max abs [m/s] "
        "| w rms [rad/s] | w mean [rad/s] | w max abs [rad/s] | beyond 4 sigma (u / w) |\n"
     << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  auto rows = [&](const std::string& set, const FitQuality& q) {
    for (const LogFit& log : q.logs)
      write_fit_row(md, set, log.source, log.t_s.size(), log.u, log.w);
    if (q.logs.size() > 1) write_fit_row(md, set, "**all " + set + " logs**", q.samples, q.u, q.w);
  };
  rows("fitting", r.fit);
  if (r.validation) rows("validation", *r.validation);
  md << "\n";
}

void write_adequacy_table(std::ostream& md, const IdentificationReport& r) {
  md << "| data | log | samples | white (Holm: adjusted p, lag) | Ljung-Box u: Q (p) | Ljung-Box "
        "w: Q (p) | lags outside "
        "band (u / w) "
        "| uncorrelated with commands | largest cross-correlation |\n"
     << "|---|---|---:|---|---:|---:|---:|---|---|\n";
  auto rows = [&](const char* set, const FitQuality& q) {
    auto row = [&](const std::string& name, const identification::Adequacy& a) {
      const identification::CrossCorrelation* worst = nullptr;
      for (const auto& c : a.cross)
        if (!worst || c.max_abs > worst->max_abs) worst = &c;
      md << "| " << set << " | " << cell(name) << " | " << a.samples << " | "
         << (a.white ? "yes" : "**no**") << " (" << num(a.p_value, 2);
      if (!a.p_value_channel.empty()) md << ", " << a.p_value_channel << " lag " << a.p_value_lag;
      md << ") | " << num(a.u.ljung_box_q, 4) << " (" << num(a.u.p_value, 2) << ") | "
         << num(a.w.ljung_box_q, 4) << " (" << num(a.w.p_value, 2) << ") | "
         << a.u.lags_outside_band << " / " << a.w.lags_outside_band << " of " << a.lags << " | "
         << (a.uncorrelated_with_commands ? "yes" : "**no**") << " | ";
      if (worst)
        md << num(worst->max_abs, 2) << " (" << worst->residual << " x " << worst->command
           << ", lag " << worst->max_lag << ")";
      md << " |\n";
    };
    for (const auto& l : q.logs) row(l.source, l.adequacy);
    if (q.logs.size() > 1) row("all", q.adequacy);
  };
  rows("fitting", r.fit);
  if (r.validation) rows("validation", *r.validation);
  md << "\n";
}

}  // namespace

std::vector<std::string> identification_figure_stems(const IdentificationReport& report) {
  std::vector<std::string> stems;
  for (std::size_t e = 0; e < report.fit.logs.size(); ++e)
    stems.push_back(log_stem("fit", e, report.fit.logs[e]));
  stems.push_back("fit-residuals");
  stems.push_back("fit-adequacy");
  if (report.validation) {
    for (std::size_t e = 0; e < report.validation->logs.size(); ++e)
      stems.push_back(log_stem("validation", e, report.validation->logs[e]));
    stems.push_back("validation-residuals");
    stems.push_back("validation-adequacy");
  }
  return stems;
}

namespace {

void write_identification_files(const IdentificationReport& r,
                                const IdentificationReportOptions& options,
                                const ReportDirectory& dir, const std::filesystem::path& root) {
  io::write_file_atomically(root / "identification.json", "results", [&](std::ostream& out) {
    out << identification_json(r, options.robot_file).dump(2) << "\n";
  });

  io::AtomicFile report(root / "report.md", "report");
  std::ostream& md = report.stream();
  md << "# Identification report\n\n";
  if (!options.command.empty()) md << "Generated by `" << options.command << "`.\n\n";
  if (r.status == identification::IdentificationStatus::kInterrupted)
    md << "**Interrupted**: the fit was stopped before it converged; this is the best estimate so "
          "far.\n\n";
  md << "Method " << identification::method_name(r.method) << ", loss "
     << identification::loss_name(r.loss);
  if (r.loss != identification::Loss::kNone)
    md << " (scale " << num(r.loss_scale, 4) << " noise deviations)";
  md << "; " << r.fit.files.size()
     << (r.fit.files.size() == 1 ? " fitting log, " : " fitting logs, ") << r.samples << " samples";
  if (r.validation)
    md << "; " << r.validation->files.size()
       << (r.validation->files.size() == 1 ? " validation log, " : " validation logs, ")
       << r.validation->samples << " samples";
  md << ". Measurement noise estimated from the data: u " << num(r.noise_u, 3) << " m/s, w "
     << num(r.noise_w, 3) << " rad/s; variance of the noise-normalized residuals "
     << num(r.residual_variance, 4)
     << " (about 1 when the model explains everything but the noise).";
  if (!options.robot_file.empty())
    md << " The identified-robot file is `" << options.robot_file << "`.";
  md << " Model (docs/model.md §1): `udot = (phi3 w^2 - phi4 u + u_ref) / phi1`, "
        "`wdot = (-phi5 u w - phi6 w + w_ref) / phi2`.\n\n";

  md << "## Parameters\n\n"
     << "Estimates with standard errors from Ceres' covariance (scaled by the residual variance) "
        "and 95% intervals (estimate ± 1.96 s.e.).\n\n";
  write_parameter_table(md, r);
  if (r.delay_s && r.delay_at_bound)
    md << "**The estimated dead time is at its search bound** (" << num(*r.delay_s, 4)
       << " s): the true one may be longer, so the value and its interval below are not "
          "estimates.\n\n";
  if (r.delay_s) {
    md << "Command dead time (the robot acts at t on the command sent at t − delay): **"
       << num(*r.delay_s, 4) << " s**";
    if (!r.delay_estimated)
      md << " (given, held).\n\n";
    else if (r.delay_std_error && r.delay_ci95)
      md << ", std error " << num(*r.delay_std_error, 3) << " s, 95% interval ["
         << num(r.delay_ci95->first, 4) << ", " << num(r.delay_ci95->second, 4)
         << "] s (white noise)"
         << (r.honest && r.honest->delay_ci95
                 ? ", [" + num(r.honest->delay_ci95->first, 4) + ", " +
                       num(r.honest->delay_ci95->second, 4) + "] s (" + r.honest->method + ")"
                 : std::string())
         << ".\n\n";
    else
      md << ".\n\n";
  }
  if (r.honest) {
    md << "### Honest intervals\n\n";
    if (r.fit.adequacy.white)
      md << "The residuals of the fit pass the whiteness test, so the intervals above hold; the "
            "sandwich ones below agree with them up to their own noise.\n\n";
    else
      md << "**The residuals of the fit are not white** (Model adequacy below): the intervals "
            "above "
            "assume white noise and are too narrow. These allow for the residuals' correlation: "
            "the "
         << r.honest->method
         << " heteroscedasticity-and-autocorrelation-consistent sandwich covariance "
         << "(Bartlett kernel, bandwidth " << r.honest->bandwidth
         << " samples by Andrews' AR(1) rule).\n\n";
    md << "| parameter | estimate | 95% interval (white noise) | 95% interval (" << r.honest->method
       << ") | width ratio |\n|---|---:|---|---|---:|\n";
    for (int i = 0; i < 6; ++i) {
      if (!r.ci95[i] || !r.honest->ci95[i] || r.fixed[i]) continue;
      const double ww = r.ci95[i]->second - r.ci95[i]->first,
                   hw = r.honest->ci95[i]->second - r.honest->ci95[i]->first;
      md << "| " << kPhiNames[i] << " | " << num(r.phi[i]) << " | [" << num(r.ci95[i]->first)
         << ", " << num(r.ci95[i]->second) << "] | [" << num(r.honest->ci95[i]->first) << ", "
         << num(r.honest->ci95[i]->second) << "] | "
         << (ww > 0.0 ? num(hw / ww, 3) : std::string("–")) << " |\n";
    }
    md << "\n";
  }
  md << "### Correlation\n\n";
  write_correlation_table(md, r);

  md << "## Fit quality\n\n"
     << "Residual = simulated − measured, per sample; NRMSE = 100 · rms(residual) / std(measured). "
        "The simulation is the fit's own (RK4 over each log interval under the held commands, the "
        "code Ceres differentiates), from each log's fitted initial state; validation logs are not "
        "fitted — only their initial (u, w) is, with phi held. With white noise the NRMSE cannot "
        "go "
        "below 100 · noise / std(measured).\n\n";
  write_fit_table(md, r);
  md << "## Model adequacy\n\n"
     << "Whiteness of the residuals (the autocorrelation at each lag 1.." << r.fit.adequacy.lags
     << " of u and w tested against white noise, Holm's step-down method over all "
     << 2 * r.fit.adequacy.lags
     << " lags; the count outside the 95% band ±1.96/√n and the Ljung–Box portmanteau, "
        "chi-square with as many degrees of freedom as lags, beside it) and their "
        "cross-correlation with the commands (Ljung's test, chi-square with "
     << 2 * r.fit.adequacy.lags + 1 << " degrees of freedom, Bonferroni over the 4 pairs). "
     << "Each verdict is a test at level " << r.fit.adequacy.alpha
     << ": white residuals are called not white (or independent ones correlated) with at most "
        "that probability. Residuals that are not white mean the model (or the noise) leaves "
        "structure in the data: the white-noise intervals are then too narrow.\n\n";
  write_adequacy_table(md, r);

  const auto stems = identification_figure_stems(r);
  std::size_t next = 0;
  auto section = [&](const std::string& set, const std::string& heading, const FitQuality& q) {
    md << "### " << heading << "\n\n";
    for (std::size_t e = 0; e < q.logs.size(); ++e) {
      const std::string& stem = stems[next++];
      dir.check_stop();
      render_figure(log_figure(set, e, q.logs[e], options), root / "figures" / stem);
      write_fit_csv(root / "fits" / (stem + ".csv"), q.logs[e]);
      md << "![Measured and simulated u, w: " << cell(q.logs[e].source) << "](figures/" << stem
         << ".svg)\n\n";
    }
    const std::string& stem = stems[next++];
    dir.check_stop();
    render_figure(residual_figure(set, q, r, options), root / "figures" / stem);
    md << "![Residuals, " << set << " data](figures/" << stem << ".svg)\n\n";
    const std::string& adequacy_stem = stems[next++];
    dir.check_stop();
    render_figure(adequacy_figure(set, q.adequacy), root / "figures" / adequacy_stem);
    md << "![Model adequacy, " << set << " data](figures/" << adequacy_stem << ".svg)\n\n";
  };
  md << "## Figures\n\n"
     << "SVG and PNG beside each other under `figures/` (with the gnuplot script `.gp` and data "
        "`.dat` that redraw them); at most "
     << options.max_plot_points
     << " points per series are drawn (longer logs every k-th sample; the histograms and the "
        "tables use every sample). Every sample is in `fits/*.csv` (t, u_ref, w_ref, u, w, u_sim, "
        "w_sim). The residual histograms are drawn against the normal density N(0, sigma^2) with "
        "sigma the noise estimate: white measurement noise and a model that fits give the one on "
        "the other.\n\n";
  section("fitting", "Fitting data", r.fit);
  if (r.validation)
    section("validation", "Validation data", *r.validation);
  else
    md << "### Validation data\n\nNo validation logs (`--validate LOG.csv...`) were given.\n\n";

  md << "## Solver\n\n| stage | iterations | initial cost | final cost | time [s] | termination |\n"
     << "|---|---:|---:|---:|---:|---|\n";
  for (const auto& s : r.stages)
    md << "| " << s.name << " | " << s.iterations << " | " << num(s.initial_cost, 6) << " | "
       << num(s.final_cost, 6) << " | " << num(s.time_s, 2) << " | " << cell(s.termination)
       << " |\n";
  md << "\n`identification.json` holds all of the above (the `identify --json` object).\n";
  report.commit();
}

}  // namespace

void write_identification_report(const IdentificationReport& r,
                                 const IdentificationReportOptions& options, ReportDirectory& dir) {
  if (options.max_plot_points == 0)
    throw InputError("identification report: max_plot_points must be > 0, got 0");
  if (options.histogram_bins < 2)
    throw InputError("identification report: histogram_bins must be > 1, got " +
                     std::to_string(options.histogram_bins));
  if (r.fit.logs.empty())
    throw InputError("identification report: the report holds no fitted log (fit.logs is empty)");
  dir.build({"figures", "fits"}, [&](const std::filesystem::path& root) {
    write_identification_files(r, options, dir, root);
  });
}

}  // namespace formtune
