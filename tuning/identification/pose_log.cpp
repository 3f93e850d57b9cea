#include "formtune/tuning/identification/pose_log.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "formtune/models/errors.hpp"
#include "formtune/tuning/identification/savitzky_golay.hpp"

namespace formtune {
namespace {

double median_interval(const std::vector<double>& t) {
  std::vector<double> dt(t.size() - 1);
  for (std::size_t k = 0; k + 1 < t.size(); ++k) dt[k] = t[k + 1] - t[k];
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  return dt[dt.size() / 2];
}

// The root mean square of finite values, scaled by the largest so that it is
// finite whenever they are (1e160 squared would overflow).
double scaled_rms(const std::vector<double>& values) {
  double largest = 0.0;
  for (double v : values) largest = std::max(largest, std::abs(v));
  if (largest == 0.0 || values.empty()) return 0.0;
  double sum = 0.0;
  for (double v : values) sum += (v / largest) * (v / largest);
  return largest * std::sqrt(sum / static_cast<double>(values.size()));
}

}  // namespace

FromPosesResult log_from_poses(const PoseLog& poses, const CommandLog& commands,
                               const FromPosesSettings& o) {
  auto fail = [](const std::string& what) { throw InputError("log from-poses: " + what); };
  if (poses.size() < kMinLogSamples) fail(poses.source + ": too few poses");
  if (commands.size() < 1) fail(commands.source + ": no command");
  if (!(o.rate_hz >= 0.0) || !std::isfinite(o.rate_hz)) fail("--rate must be > 0");
  if (!(o.half_window_s >= 0.0) || !std::isfinite(o.half_window_s)) fail("--window must be > 0");
  if (!(o.max_gap_s >= 0.0) || !std::isfinite(o.max_gap_s)) fail("--gap must be > 0");
  if (o.degree < 1 || o.degree > 5)
    fail("--degree must be in 1..5, got " + std::to_string(o.degree));
  if (!std::isfinite(o.offset_a)) fail("--offset must be finite");

  FromPosesResult r;
  const double dt_median = median_interval(poses.t);
  // The median interval of a uniform log is its period up to rounding (0.02 s
  // becomes 0.019999999999999574 by subtraction): the rate is rounded to 6
  // significant digits so that the grid falls on the poses' own times.
  auto round6 = [](double v) {
    const double scale = std::pow(10.0, 5 - std::floor(std::log10(v)));
    return std::round(v * scale) / scale;
  };
  r.rate_hz = o.rate_hz > 0.0 ? o.rate_hz : round6(1.0 / dt_median);
  r.half_window_s = o.half_window_s > 0.0 ? o.half_window_s : std::max(0.1, 3.0 * dt_median);
  r.max_gap_s = o.max_gap_s > 0.0 ? o.max_gap_s : std::max(0.2, 10.0 * dt_median);

  // Unwrapped heading.
  std::vector<double> psi = poses.psi;
  for (std::size_t k = 1; k < psi.size(); ++k) {
    const double step = poses.psi[k] - poses.psi[k - 1];
    psi[k] =
        psi[k - 1] + step - 2.0 * std::numbers::pi * std::round(step / (2.0 * std::numbers::pi));
  }
  // Segments of poses between gaps.
  std::vector<std::pair<std::size_t, std::size_t>> spans;  // [a, b)
  std::size_t a = 0;
  for (std::size_t k = 1; k <= poses.size(); ++k)
    if (k == poses.size() || poses.t[k] - poses.t[k - 1] > r.max_gap_s) {
      if (k < poses.size()) ++r.gaps;
      spans.emplace_back(a, k);
      a = k;
    }
  // The rows of the resampled log, counted before any is made: a high --rate
  // would otherwise grow the grid without bound.
  double rows = 0.0;
  for (const auto& [s, e] : spans) {
    const double first = std::max(poses.t[s] + r.half_window_s, commands.t.front());
    const double last = poses.t[e - 1] - r.half_window_s;
    if (last >= first) rows += std::floor((last - first) * r.rate_hz) + 1.0;
  }
  if (rows > kMaxFromPosesRows) {
    std::ostringstream m;
    m << "--rate " << r.rate_hz << " Hz: the log would have " << rows
      << " rows, more than the limit of " << kMaxFromPosesRows
      << " (about 100 bytes each; identify reads logs up to 256 MiB)";
    fail(m.str());
  }
  const identification::SavitzkyGolaySettings sg{o.degree, r.half_window_s};
  std::vector<double> all_u, all_lateral;  // for the rms, at most kMaxFromPosesRows
  for (const auto& [s, e] : spans) {
    const double first = std::max(poses.t[s] + r.half_window_s, commands.t.front());
    const double last = poses.t[e - 1] - r.half_window_s;
    if (e - s < static_cast<std::size_t>(o.degree) + 2 || !(last >= first)) {
      ++r.dropped_segments;
      continue;
    }
    // The grid t = k / rate in whole numbers k, counted in doubles: exact
    // while |k| < 2^53, which bounds the times (no integer to overflow).
    const double k_first = std::ceil(first * r.rate_hz - 1e-9);
    const double k_last = std::floor(last * r.rate_hz + 1e-9);
    constexpr double kExactWhole = 9007199254740992.0;  // 2^53
    if (!(std::abs(k_first) < kExactWhole && std::abs(k_last) < kExactWhole))
      fail(poses.source + ": the pose times (up to " + std::to_string(poses.t[e - 1]) +
           " s) are too large for a grid at " + std::to_string(r.rate_hz) +
           " Hz: times times the rate must stay below 2^53");
    // No derivative uses points across a pose interval longer than the half
    // window (shorter than the gap, so not cut): a grid time whose window
    // [t - hw, t + hw] reaches into such an interval is left out. Its fit
    // would be one-sided or straddle the hole (a 0.18 s interval gave
    // u = -2.09 m/s where the truth was 0.17).
    std::vector<std::pair<double, double>> long_intervals;
    for (std::size_t i = s; i + 1 < e; ++i)
      if (poses.t[i + 1] - poses.t[i] > r.half_window_s)
        long_intervals.emplace_back(poses.t[i], poses.t[i + 1]);
    std::vector<double> grid;
    std::size_t next_long = 0;  // the first long interval whose zone does not end before t
    bool in_hole = false;
    for (double k = k_first;; k += 1.0) {  // bounded: at most `rows` in all (checked above)
      const double t = k / r.rate_hz;
      if (t > last + 1e-9) break;
      while (next_long < long_intervals.size() &&
             t >= long_intervals[next_long].second + r.half_window_s)
        ++next_long;
      const bool reaches_hole = next_long < long_intervals.size() &&
                                t > long_intervals[next_long].first - r.half_window_s;
      if (!reaches_hole) {
        grid.push_back(t);
        in_hole = false;
        continue;
      }
      ++r.hole_samples;
      if (!in_hole) {
        ++r.hole_count;
        if (r.holes.size() < kMaxReportedHoles) r.holes.emplace_back(t, t);
      } else if (r.hole_count <= kMaxReportedHoles) {
        r.holes.back().second = t;
      }
      in_hole = true;
    }
    if (grid.size() < kMinLogSamples) {
      ++r.dropped_segments;
      continue;
    }
    const std::vector<double> ts(poses.t.begin() + s, poses.t.begin() + e);
    const auto fx =
        identification::savitzky_golay_at(ts, {poses.x.begin() + s, poses.x.begin() + e}, grid, sg);
    const auto fy =
        identification::savitzky_golay_at(ts, {poses.y.begin() + s, poses.y.begin() + e}, grid, sg);
    const auto fp =
        identification::savitzky_golay_at(ts, {psi.begin() + s, psi.begin() + e}, grid, sg);
    IdentificationLog log;
    log.source = poses.source + "#" + std::to_string(r.segments.size() + 1);
    std::size_t j = 0;
    for (std::size_t k = 0; k < grid.size(); ++k) {
      const double c = std::cos(fp.value[k]), sn = std::sin(fp.value[k]);
      const double xd = fx.derivative[k], yd = fy.derivative[k], w = fp.derivative[k];
      const double u = xd * c + yd * sn;
      const double lateral = -xd * sn + yd * c - o.offset_a * w;
      if (!std::isfinite(u) || !std::isfinite(w) || !std::isfinite(lateral)) {
        std::ostringstream m;
        m.precision(17);
        m << poses.source << ": the velocities at t = " << grid[k] << " s are not finite (u = " << u
          << ", w = " << w << "): the poses around that time are too large to differentiate";
        fail(m.str());
      }
      // A command logged at the sample's time (up to rounding) acts from it on.
      // "Up to rounding" is absolute: 1 ns, or 4 ulps of the time where that
      // is more (4.8e-7 s at Unix times ~1e9 s). A tolerance relative to |t|
      // (it was 1e-9 |t|) moved every command of a Unix-time log a whole
      // second early.
      const double same_time_s =
          std::max(1e-9, 4.0 * std::numeric_limits<double>::epsilon() * std::abs(grid[k]));
      while (j + 1 < commands.size() && commands.t[j + 1] <= grid[k] + same_time_s) ++j;
      log.t.push_back(grid[k]);
      log.u_ref.push_back(commands.u_ref[j]);
      log.w_ref.push_back(commands.w_ref[j]);
      log.u.push_back(u);
      log.w.push_back(w);
      all_u.push_back(u);
      all_lateral.push_back(lateral);
      r.lateral_max_abs = std::max(r.lateral_max_abs, std::abs(lateral));
    }
    r.segments.push_back(std::move(log));
  }
  if (r.segments.empty())
    fail(poses.source + ": no stretch of poses of at least " + std::to_string(kMinLogSamples) +
         " samples overlaps the commands (from t = " + std::to_string(commands.t.front()) + " s)");
  r.u_rms = scaled_rms(all_u);
  r.lateral_rms = scaled_rms(all_lateral);
  return r;
}

}  // namespace formtune
