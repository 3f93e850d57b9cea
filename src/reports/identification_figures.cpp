#include "formtune/reports/detail/identification_figures.hpp"
#include "formtune/reports/detail/report_text.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <numbers>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

namespace formtune {

namespace {

using identification::ChannelFit;
using identification::FitQuality;
using identification::IdentificationReport;
using identification::LogFit;

using detail::num;  // the figures' titles, as the tables write them
using detail::pct;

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

}  // namespace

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

}  // namespace formtune
