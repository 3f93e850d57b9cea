#include "formtune/tuning/identification/pose_log.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <ostream>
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

void put_number(std::ostream& out, double v) {
  char buffer[64];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  out.write(buffer, ptr - buffer);
}

// Whether the header row (the first line that is not blank or a comment) names `column`.
bool header_has(const std::string& path, const std::string& column) {
  std::ifstream in(path);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 BOM
    first = false;
    const auto start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#') continue;
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) {
      const auto b = cell.find_first_not_of(" \t\r"), e = cell.find_last_not_of(" \t\r");
      if (b != std::string::npos && cell.substr(b, e - b + 1) == column) return true;
    }
    return false;
  }
  return false;
}

}  // namespace

PoseLog read_pose_log(const std::string& path) {
  CsvColumns table = read_csv_columns(path, {"t", "x", "y", "psi"}, kMinLogSamples);
  PoseLog p;
  p.source = path;
  p.t = std::move(table.columns[0]);
  p.x = std::move(table.columns[1]);
  p.y = std::move(table.columns[2]);
  p.psi = std::move(table.columns[3]);
  return p;
}

void write_pose_log(std::ostream& out, const PoseLog& poses,
                    const std::vector<std::string>& comments) {
  for (const auto& c : comments) out << "# " << c << "\n";
  out << "t,x,y,psi\n";
  for (std::size_t k = 0; k < poses.size(); ++k) {
    put_number(out, poses.t[k]);
    out << ',';
    put_number(out, poses.x[k]);
    out << ',';
    put_number(out, poses.y[k]);
    out << ',';
    put_number(out, poses.psi[k]);
    out << '\n';
  }
}

FromPosesResult log_from_poses(const PoseLog& poses, const CommandLog& commands,
                               const FromPosesOptions& o) {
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
  const identification::SavitzkyGolayOptions sg{o.degree, r.half_window_s};
  double u2 = 0.0, v2 = 0.0;
  std::size_t count = 0;
  for (const auto& [s, e] : spans) {
    const double first = std::max(poses.t[s] + r.half_window_s, commands.t.front());
    const double last = poses.t[e - 1] - r.half_window_s;
    if (e - s < static_cast<std::size_t>(o.degree) + 2 || !(last >= first)) {
      ++r.dropped_segments;
      continue;
    }
    std::vector<double> grid;
    for (long k = static_cast<long>(std::ceil(first * r.rate_hz - 1e-9));; ++k) {
      const double t = static_cast<double>(k) / r.rate_hz;
      if (t > last + 1e-9) break;
      grid.push_back(t);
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
      // A command logged at the sample's time (up to rounding) acts from it on.
      while (j + 1 < commands.size() &&
             commands.t[j + 1] <= grid[k] + 1e-9 * std::max(1.0, std::abs(grid[k])))
        ++j;
      log.t.push_back(grid[k]);
      log.u_ref.push_back(commands.u_ref[j]);
      log.w_ref.push_back(commands.w_ref[j]);
      log.u.push_back(u);
      log.w.push_back(w);
      u2 += u * u;
      v2 += lateral * lateral;
      r.lateral_max_abs = std::max(r.lateral_max_abs, std::abs(lateral));
      ++count;
    }
    r.segments.push_back(std::move(log));
  }
  if (r.segments.empty())
    fail(poses.source + ": no stretch of poses of at least " + std::to_string(kMinLogSamples) +
         " samples overlaps the commands (from t = " + std::to_string(commands.t.front()) + " s)");
  r.u_rms = std::sqrt(u2 / static_cast<double>(count));
  r.lateral_rms = std::sqrt(v2 / static_cast<double>(count));
  return r;
}

void write_segmented_log(std::ostream& out, const std::vector<IdentificationLog>& segments,
                         const std::vector<std::string>& comments) {
  for (const auto& c : comments) out << "# " << c << "\n";
  out << "t,u_ref,w_ref,u,w,segment\n";
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const IdentificationLog& log = segments[s];
    for (std::size_t k = 0; k < log.size(); ++k) {
      put_number(out, log.t[k]);
      out << ',';
      put_number(out, log.u_ref[k]);
      out << ',';
      put_number(out, log.w_ref[k]);
      out << ',';
      put_number(out, log.u[k]);
      out << ',';
      put_number(out, log.w[k]);
      out << ',' << s + 1 << '\n';
    }
  }
}

std::vector<IdentificationLog> read_identification_logs(const std::string& path) {
  if (!header_has(path, "segment")) return {read_identification_log(path)};
  CsvColumns table =
      read_csv_columns(path, {"t", "u_ref", "w_ref", "u", "w", "segment"}, kMinLogSamples);
  std::vector<IdentificationLog> out;
  const auto& seg = table.columns[5];
  for (std::size_t k = 0; k < seg.size(); ++k) {
    if (k > 0 && seg[k] < seg[k - 1])
      throw InputError(path + ": line " + std::to_string(table.lines[k]) +
                       " (segment): segments must not decrease, got " + std::to_string(seg[k]) +
                       " after " + std::to_string(seg[k - 1]));
    if (k == 0 || seg[k] != seg[k - 1]) {
      std::ostringstream name;
      name << path << "#" << seg[k];
      out.push_back({});
      out.back().source = name.str();
    }
    IdentificationLog& log = out.back();
    log.t.push_back(table.columns[0][k]);
    log.u_ref.push_back(table.columns[1][k]);
    log.w_ref.push_back(table.columns[2][k]);
    log.u.push_back(table.columns[3][k]);
    log.w.push_back(table.columns[4][k]);
  }
  for (const auto& log : out)
    if (log.size() < kMinLogSamples)
      throw InputError(log.source +
                       ": too few samples in the segment: " + std::to_string(log.size()) +
                       ", need at least " + std::to_string(kMinLogSamples));
  return out;
}

}  // namespace formtune
