#include "formtune/tuning/identification/identification_report.hpp"

#include "formtune/io/atomic_file.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "formtune/plot/plot.hpp"
#include "formtune/models/errors.hpp"

namespace formtune {

namespace {

using identification::ChannelFit;
using identification::FitQuality;
using identification::IdentificationReport;
using identification::LogFit;

nlohmann::json opt_number(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json channel_json(const ChannelFit& c) {
  return {{"nrmse", opt_number(c.nrmse_pct)},
          {"rms", c.rms},
          {"mean", c.mean},
          {"max_abs", c.max_abs},
          {"outliers", c.outliers}};
}

nlohmann::json whiteness_json(const identification::Whiteness& w) {
  return {{"white", w.white},
          {"ljung_box", {{"q", w.ljung_box_q}, {"p_value", w.p_value}}},
          {"lags_outside_band", w.lags_outside_band},
          {"autocorrelation", w.autocorrelation}};
}

nlohmann::json adequacy_json(const identification::Adequacy& a) {
  nlohmann::json cross = nlohmann::json::array();
  for (const auto& c : a.cross)
    cross.push_back({{"residual", c.residual},
                     {"command", c.command},
                     {"max_abs", c.max_abs},
                     {"max_lag", c.max_lag},
                     {"statistic", c.statistic},
                     {"p_value", c.p_value},
                     {"uncorrelated", c.uncorrelated},
                     {"values", c.values}});
  return {{"white", a.white},
          {"uncorrelated_with_commands", a.uncorrelated_with_commands},
          {"alpha", a.alpha},
          {"lags", a.lags},
          {"band", a.band},
          {"samples", a.samples},
          {"ljung_box",
           {{"u", {{"q", a.u.ljung_box_q}, {"p_value", a.u.p_value}, {"dof", a.lags}}},
            {"w", {{"q", a.w.ljung_box_q}, {"p_value", a.w.p_value}, {"dof", a.lags}}}}},
          {"u", whiteness_json(a.u)},
          {"w", whiteness_json(a.w)},
          {"cross_correlation", cross}};
}

nlohmann::json fit_json(const FitQuality& q) {
  nlohmann::json logs = nlohmann::json::array();
  for (const auto& l : q.logs)
    logs.push_back({{"file", l.source},
                    {"samples", l.t_s.size()},
                    {"u_nrmse", opt_number(l.u.nrmse_pct)},
                    {"w_nrmse", opt_number(l.w.nrmse_pct)},
                    {"adequacy", adequacy_json(l.adequacy)}});
  return {{"u_nrmse", opt_number(q.u.nrmse_pct)},
          {"w_nrmse", opt_number(q.w.nrmse_pct)},
          {"u", channel_json(q.u)},
          {"w", channel_json(q.w)},
          {"samples", q.samples},
          {"files", q.files},
          {"adequacy", adequacy_json(q.adequacy)},
          {"logs", logs}};
}

}  // namespace

IdentifiedRobot identified_robot_of(const IdentificationReport& report) {
  IdentifiedRobot robot;
  robot.phi = report.phi;
  robot.std_error = report.std_error;
  robot.covariance = report.covariance;
  robot.unidentifiable = report.unidentifiable;
  for (int i = 0; i < 6; ++i)
    if (report.fixed[i]) robot.fixed.push_back(kPhiNames[i]);
  robot.files = report.fit.files;
  robot.method = identification::method_name(report.method);
  robot.loss = identification::loss_name(report.loss);
  robot.samples = report.samples;
  robot.delay_s = report.delay_s;
  return robot;
}

nlohmann::json identification_json(const IdentificationReport& r, const std::string& out_path) {
  nlohmann::json j;
  j["phi"] = std::vector<double>(r.phi.data(), r.phi.data() + 6);
  j["std_error"] = nlohmann::json::array();
  j["ci95"] = nlohmann::json::array();
  j["correlation"] = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    j["std_error"].push_back(opt_number(r.std_error[i]));
    j["ci95"].push_back(r.ci95[i] ? nlohmann::json({r.ci95[i]->first, r.ci95[i]->second})
                                  : nlohmann::json(nullptr));
    nlohmann::json row = nlohmann::json::array();
    for (int k = 0; k < 6; ++k) row.push_back(opt_number(r.correlation[i][k]));
    j["correlation"].push_back(row);
  }
  nlohmann::json cov = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int k = 0; k < 6; ++k) row.push_back(r.covariance(i, k));
    cov.push_back(row);
  }
  j["covariance"] = cov;
  j["fit"] = fit_json(r.fit);
  j["validation"] = r.validation ? fit_json(*r.validation) : nlohmann::json(nullptr);
  j["unidentifiable"] = r.unidentifiable;
  nlohmann::json reasons = nlohmann::json::object();
  for (const auto& [name, why] : r.reasons) reasons[name] = why;
  j["reasons"] = reasons;
  nlohmann::json fixed = nlohmann::json::array();
  for (int i = 0; i < 6; ++i)
    if (r.fixed[i]) fixed.push_back(kPhiNames[i]);
  j["fixed"] = fixed;
  j["method"] = identification::method_name(r.method);
  j["loss"] = {{"type", identification::loss_name(r.loss)},
               {"scale", r.loss == identification::Loss::kNone ? nlohmann::json(nullptr)
                                                               : nlohmann::json(r.loss_scale)}};
  j["samples"] = r.samples;
  j["files"] = r.fit.files;
  j["noise"] = {{"u", r.noise_u}, {"w", r.noise_w}};
  j["residual_variance"] = r.residual_variance;
  j["delay_s"] = opt_number(r.delay_s);
  j["delay"] = r.delay_s
                   ? nlohmann::json{{"estimated", r.delay_estimated},
                                    {"std_error", opt_number(r.delay_std_error)},
                                    {"ci95", r.delay_ci95 ? nlohmann::json({r.delay_ci95->first,
                                                                            r.delay_ci95->second})
                                                          : nlohmann::json(nullptr)}}
                   : nlohmann::json(nullptr);
  if (r.honest) {
    nlohmann::json se = nlohmann::json::array(), ci = nlohmann::json::array();
    for (int i = 0; i < 6; ++i) {
      se.push_back(opt_number(r.honest->std_error[i]));
      ci.push_back(r.honest->ci95[i]
                       ? nlohmann::json({r.honest->ci95[i]->first, r.honest->ci95[i]->second})
                       : nlohmann::json(nullptr));
    }
    j["honest"] = {
        {"method", r.honest->method},
        {"bandwidth", r.honest->bandwidth},
        {"std_error", se},
        {"ci95", ci},
        {"delay_std_error", opt_number(r.honest->delay_std_error)},
        {"delay_ci95", r.honest->delay_ci95 ? nlohmann::json({r.honest->delay_ci95->first,
                                                              r.honest->delay_ci95->second})
                                            : nlohmann::json(nullptr)}};
  } else {
    j["honest"] = nullptr;
  }
  j["adequacy"] = adequacy_json(r.fit.adequacy);
  j["equation_error_phi"] =
      std::vector<double>(r.equation_error_phi.data(), r.equation_error_phi.data() + 6);
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& s : r.stages)
    stages.push_back({{"stage", s.name},
                      {"iterations", s.iterations},
                      {"initial_cost", s.initial_cost},
                      {"final_cost", s.final_cost},
                      {"termination", s.termination},
                      {"time_s", s.time_s}});
  j["solver"] = stages;
  j["interrupted"] = r.interrupted;
  j["out"] = out_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(out_path);
  return j;
}

namespace {

/// Units of phi1 … phi6 (docs/model.md §1).
constexpr std::array<const char*, 6> kPhiUnits = {"s", "s", "s·m/rad²", "–", "s/m", "–"};

std::string num(double v, int precision = 6) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

std::string pct(const std::optional<double>& v) {
  if (!v) return "n/a";
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << *v << " %";
  return s.str();
}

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

/// Every k-th sample, so that at most max_points are drawn (the last one too).
std::vector<std::size_t> plot_indices(std::size_t n, std::size_t max_points) {
  const std::size_t stride = std::max<std::size_t>(1, (n + max_points - 1) / max_points);
  std::vector<std::size_t> idx;
  for (std::size_t k = 0; k < n; k += stride) idx.push_back(k);
  if (n > 0 && idx.back() != n - 1) idx.push_back(n - 1);
  return idx;
}

PlotSeries series(std::string title, const std::vector<double>& t, const std::vector<double>& y,
                  const std::vector<std::size_t>& idx, std::string style) {
  PlotSeries s;
  s.title = std::move(title);
  s.style = std::move(style);
  for (std::size_t k : idx) {
    s.x.push_back(t[k]);
    s.y.push_back(y[k]);
  }
  return s;
}

const char* kMeasuredStyle = "points pt 7 ps 0.3 lc rgb '#1f77b4'";
const char* kSimulatedStyle = "lines lw 1.5 lc rgb '#d62728'";

struct Channel {
  const char* name;  ///< "u" / "w"
  const char* what;  ///< "linear velocity" / "angular velocity"
  const char* unit;  ///< "m/s" / "rad/s"
};
constexpr Channel kChannels[2] = {{"u", "linear velocity", "m/s"},
                                  {"w", "angular velocity", "rad/s"}};

Figure log_figure(const std::string& set_title, std::size_t index, const LogFit& log,
                  const IdentificationReportOptions& options) {
  Figure fig;
  fig.title = "Measured and simulated velocities, " + set_title + " log " +
              std::to_string(index + 1) + ": " +
              std::filesystem::path(log.source).filename().string();
  fig.height_px = 800;
  const auto idx = plot_indices(log.t_s.size(), options.max_plot_points);
  for (int c = 0; c < 2; ++c) {
    const Channel& ch = kChannels[c];
    const ChannelFit& q = c == 0 ? log.u : log.w;
    PlotPanel panel;
    panel.title = std::string(ch.what) + " " + ch.name + " (NRMSE " + pct(q.nrmse_pct) + ")";
    panel.xlabel = "t [s]";
    panel.ylabel = std::string(ch.name) + " [" + ch.unit + "]";
    panel.series.push_back(
        series("measured", log.t_s, c == 0 ? log.u_measured : log.w_measured, idx, kMeasuredStyle));
    panel.series.push_back(series("simulated", log.t_s, c == 0 ? log.u_simulated : log.w_simulated,
                                  idx, kSimulatedStyle));
    fig.panels.push_back(std::move(panel));
  }
  return fig;
}

/// Probability-density histogram of r over [lo, hi] (bin centres, densities).
PlotSeries histogram(const std::vector<double>& r, double lo, double hi, int bins,
                     std::string title) {
  PlotSeries s;
  s.title = std::move(title);
  s.style = "boxes fs solid 0.5 lc rgb '#1f77b4'";
  const double width = (hi - lo) / bins;
  std::vector<double> count(bins, 0.0);
  for (double v : r) {
    if (v < lo || v > hi) continue;
    count[std::min(bins - 1, static_cast<int>((v - lo) / width))] += 1.0;
  }
  const double n = static_cast<double>(r.size());
  for (int b = 0; b < bins; ++b) {
    s.x.push_back(lo + (b + 0.5) * width);
    s.y.push_back(n > 0 ? count[b] / (n * width) : 0.0);
  }
  return s;
}

PlotSeries gaussian(double sigma, double lo, double hi) {
  PlotSeries s;
  s.title = "N(0, " + num(sigma, 3) + "^2)";
  s.style = "lines lw 1.5 lc rgb '#d62728'";
  const int n = 201;
  for (int k = 0; k < n; ++k) {
    const double x = lo + (hi - lo) * k / (n - 1);
    s.x.push_back(x);
    s.y.push_back(std::exp(-0.5 * x * x / (sigma * sigma)) /
                  (sigma * std::sqrt(2.0 * std::numbers::pi)));
  }
  return s;
}

/// Residuals (simulated − measured) against time, one series per log, and their
/// histograms over all logs of the set against the normal density with the
/// noise estimate as standard deviation (what white measurement noise gives).
Figure residual_figure(const std::string& set_title, const FitQuality& q,
                       const IdentificationReport& r, const IdentificationReportOptions& options) {
  Figure fig;
  fig.title = "Residuals (simulated - measured), " + set_title + " data";
  fig.columns = 2;
  fig.height_px = 850;
  const double noise[2] = {r.noise_u, r.noise_w};
  for (int c = 0; c < 2; ++c) {
    const Channel& ch = kChannels[c];
    PlotPanel panel;
    panel.title = std::string(ch.name) + " residual against time";
    panel.xlabel = "t [s]";
    panel.ylabel = std::string(ch.name) + " residual [" + ch.unit + "]";
    for (std::size_t e = 0; e < q.logs.size(); ++e) {
      const LogFit& log = q.logs[e];
      const auto& sim = c == 0 ? log.u_simulated : log.w_simulated;
      const auto& meas = c == 0 ? log.u_measured : log.w_measured;
      std::vector<double> res(sim.size());
      for (std::size_t k = 0; k < sim.size(); ++k) res[k] = sim[k] - meas[k];
      panel.series.push_back(series(
          std::to_string(e + 1) + ": " + std::filesystem::path(log.source).filename().string(),
          log.t_s, res, plot_indices(res.size(), options.max_plot_points), "points pt 7 ps 0.25"));
    }
    fig.panels.push_back(std::move(panel));
  }
  for (int c = 0; c < 2; ++c) {
    const Channel& ch = kChannels[c];
    std::vector<double> res;
    for (const LogFit& log : q.logs) {
      const auto& sim = c == 0 ? log.u_simulated : log.w_simulated;
      const auto& meas = c == 0 ? log.u_measured : log.w_measured;
      for (std::size_t k = 0; k < sim.size(); ++k) res.push_back(sim[k] - meas[k]);
    }
    // Range: all residuals, but no wider than ±8 noise deviations (outliers
    // would squeeze the bulk into one bin); those outside are counted in the title.
    double lo = *std::min_element(res.begin(), res.end());
    double hi = *std::max_element(res.begin(), res.end());
    const double limit = 8.0 * noise[c];
    lo = std::max(lo, -limit);
    hi = std::min(hi, limit);
    if (!(hi > lo)) {
      const double half = std::max({std::abs(lo) * 1e-3, noise[c], 1e-12});
      lo -= half;
      hi += half;
    }
    const auto outside =
        std::count_if(res.begin(), res.end(), [&](double v) { return v < lo || v > hi; });
    PlotPanel panel;
    panel.title =
        std::string(ch.name) + " residual histogram (" + std::to_string(res.size()) + " samples" +
        (outside ? ", " + std::to_string(outside) + " beyond 8 sigma not shown" : std::string()) +
        ")";
    panel.xlabel = std::string(ch.name) + " residual [" + ch.unit + "]";
    panel.ylabel = std::string("density [1/(") + ch.unit + ")]";
    panel.series.push_back(histogram(res, lo, hi, options.histogram_bins, "residual density"));
    panel.series.push_back(gaussian(noise[c], lo, hi));
    fig.panels.push_back(std::move(panel));
  }
  return fig;
}

void write_fit_csv(const std::filesystem::path& path, const LogFit& log) {
  io::AtomicFile file(path, "fit table");
  std::ostream& out = file.stream();
  out << "# " << log.source
      << ": measured and simulated velocities (residual = simulated - measured)\n"
      << "t,u_ref,w_ref,u,w,u_sim,w_sim\n"
      << std::setprecision(10);
  for (std::size_t k = 0; k < log.t_s.size(); ++k)
    out << log.t_s[k] << "," << log.u_ref[k] << "," << log.w_ref[k] << "," << log.u_measured[k]
        << "," << log.w_measured[k] << "," << log.u_simulated[k] << "," << log.w_simulated[k]
        << "\n";
  file.commit();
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

}  // namespace

namespace {

/// The residuals' autocorrelation and their cross-correlation with the
/// commands (pooled over the set's logs) against the 95% band of white noise.
Figure adequacy_figure(const std::string& set_title, const identification::Adequacy& a) {
  Figure fig;
  fig.title = "Model adequacy, " + set_title +
              " data: correlations of the residuals (95% band of white noise)";
  fig.height_px = 800;
  auto band = [&](double lo, double hi) {
    PlotSeries plus, minus;
    plus.title = "95% band";
    plus.style = "lines dt 2 lc rgb '#555555'";
    minus.title = "";
    minus.style = plus.style;
    for (double x : {lo, hi}) {
      plus.x.push_back(x);
      plus.y.push_back(a.band);
      minus.x.push_back(x);
      minus.y.push_back(-a.band);
    }
    return std::make_pair(plus, minus);
  };
  PlotPanel acf;
  acf.title = "autocorrelation of the residuals (Ljung-Box p: u " + num(a.u.p_value, 2) + ", w " +
              num(a.w.p_value, 2) + ")";
  acf.xlabel = "lag [samples]";
  acf.ylabel = "r";
  const char* colours[4] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  for (int c = 0; c < 2; ++c) {
    PlotSeries sr;
    sr.title = std::string(kChannels[c].name) + " residual";
    sr.style = std::string("linespoints pt 7 ps 0.5 lc rgb '") + colours[c] + "'";
    const auto& r = c == 0 ? a.u.autocorrelation : a.w.autocorrelation;
    for (std::size_t k = 0; k < r.size(); ++k) {
      sr.x.push_back(static_cast<double>(k + 1));
      sr.y.push_back(r[k]);
    }
    acf.series.push_back(std::move(sr));
  }
  auto [p1, m1] = band(1.0, std::max(1, a.lags));
  acf.series.push_back(p1);
  acf.series.push_back(m1);
  fig.panels.push_back(std::move(acf));
  PlotPanel ccf;
  ccf.title = "cross-correlation of the residuals with the commands (lag > 0: command leads)";
  ccf.xlabel = "lag [samples]";
  ccf.ylabel = "r";
  for (std::size_t i = 0; i < a.cross.size(); ++i) {
    const auto& c = a.cross[i];
    PlotSeries sr;
    sr.title = c.residual + " residual x " + c.command;
    sr.style = std::string("lines lw 1.5 lc rgb '") + colours[i % 4] + "'";
    for (std::size_t k = 0; k < c.values.size(); ++k) {
      sr.x.push_back(static_cast<double>(static_cast<int>(k) - a.lags));
      sr.y.push_back(c.values[k]);
    }
    ccf.series.push_back(std::move(sr));
  }
  auto [p2, m2] = band(-a.lags, a.lags);
  ccf.series.push_back(p2);
  ccf.series.push_back(m2);
  fig.panels.push_back(std::move(ccf));
  return fig;
}

void write_adequacy_table(std::ostream& md, const IdentificationReport& r) {
  md << "| data | log | samples | white | Ljung-Box u: Q (p) | Ljung-Box w: Q (p) | lags outside "
        "band (u / w) "
        "| uncorrelated with commands | largest cross-correlation |\n"
     << "|---|---|---:|---|---:|---:|---:|---|---|\n";
  auto rows = [&](const char* set, const FitQuality& q) {
    auto row = [&](const std::string& name, const identification::Adequacy& a) {
      const identification::CrossCorrelation* worst = nullptr;
      for (const auto& c : a.cross)
        if (!worst || c.max_abs > worst->max_abs) worst = &c;
      md << "| " << set << " | " << cell(name) << " | " << a.samples << " | "
         << (a.white ? "yes" : "**no**") << " | " << num(a.u.ljung_box_q, 4) << " ("
         << num(a.u.p_value, 2) << ") | " << num(a.w.ljung_box_q, 4) << " (" << num(a.w.p_value, 2)
         << ") | " << a.u.lags_outside_band << " / " << a.w.lags_outside_band << " of " << a.lags
         << " | " << (a.uncorrelated_with_commands ? "yes" : "**no**") << " | ";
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

void write_identification_report(const IdentificationReport& r,
                                 const IdentificationReportOptions& options,
                                 const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  if (options.max_plot_points == 0)
    throw InputError("identification report: max_plot_points must be > 0, got 0");
  if (options.histogram_bins < 2)
    throw InputError("identification report: histogram_bins must be > 1, got " +
                     std::to_string(options.histogram_bins));
  if (r.fit.logs.empty())
    throw InputError("identification report: the report holds no fitted log (fit.logs is empty)");
  std::error_code ec;
  fs::create_directories(dir / "figures", ec);
  if (!ec) fs::create_directories(dir / "fits", ec);
  if (ec) throw InputError(dir.string() + ": cannot create the directory (" + ec.message() + ")");

  io::write_file_atomically(dir / "identification.json", "results", [&](std::ostream& out) {
    out << identification_json(r, options.robot_file).dump(2) << "\n";
  });

  io::AtomicFile report(dir / "report.md", "report");
  std::ostream& md = report.stream();
  md << "# Identification report\n\n";
  if (!options.command.empty()) md << "Generated by `" << options.command << "`.\n\n";
  if (r.interrupted)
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
     << "Whiteness of the residuals (autocorrelation at lags 1.." << r.fit.adequacy.lags
     << " against the 95% band ±1.96/√n, and the Ljung–Box portmanteau, chi-square with as many "
        "degrees "
        "of freedom as lags) and their cross-correlation with the commands (Ljung's test, "
        "chi-square with "
     << 2 * r.fit.adequacy.lags + 1 << " degrees of freedom). Each verdict is a test at level "
     << r.fit.adequacy.alpha
     << ", Bonferroni-split over its channels. Residuals that are not white mean the model (or the "
        "noise) leaves structure in the data: the white-noise intervals are then too narrow.\n\n";
  write_adequacy_table(md, r);

  const auto stems = identification_figure_stems(r);
  std::size_t next = 0;
  auto section = [&](const std::string& set, const std::string& heading, const FitQuality& q) {
    md << "### " << heading << "\n\n";
    for (std::size_t e = 0; e < q.logs.size(); ++e) {
      const std::string& stem = stems[next++];
      render_figure(log_figure(set, e, q.logs[e], options), dir / "figures" / stem);
      write_fit_csv(dir / "fits" / (stem + ".csv"), q.logs[e]);
      md << "![Measured and simulated u, w: " << cell(q.logs[e].source) << "](figures/" << stem
         << ".svg)\n\n";
    }
    const std::string& stem = stems[next++];
    render_figure(residual_figure(set, q, r, options), dir / "figures" / stem);
    md << "![Residuals, " << set << " data](figures/" << stem << ".svg)\n\n";
    const std::string& adequacy_stem = stems[next++];
    render_figure(adequacy_figure(set, q.adequacy), dir / "figures" / adequacy_stem);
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

}  // namespace formtune
