#include "formtune/reports/simulate_report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/reports/plot.hpp"
#include "formtune/reports/report_directory.hpp"
#include "formtune/reports/reproduce_report.hpp"
#include "formtune/formats/result_output.hpp"

namespace formtune {

namespace {

/// The ISE unit of a variable of q: angles (beta, theta) give rad² s,
/// lengths (d1, d2, rho1, bx_i, by_i, xc, yc) m² s.
const char* ise_unit(const std::string& variable) {
  return variable == "beta" || variable == "theta" ? "rad² s" : "m² s";
}

/// Writes `text` whole or not at all (a temporary beside it, renamed).
void write_atomically(const std::filesystem::path& path, const std::string& text) {
  io::write_file_atomically(path, "report file", [&](std::ostream& out) { out << text; });
}

std::string scenario_summary(const Scenario& s) {
  std::ostringstream os;
  os << (s.simulation.sample_time_s
             ? "Sampled mode (Ts = " + format_number(*s.simulation.sample_time_s, 6) +
                   " s, zero-order hold)"
             : std::string("Continuous mode"))
     << ", " << format_number(s.simulation.duration_s, 6) << " s, reference ";
  if (s.reference.type == PathType::kWaypoints) {
    const WaypointPath& w = *s.reference.waypoints;
    os << "waypoints (" << w.size() << " rows "
       << (s.reference.waypoints_file.empty() ? std::string("given inline")
                                              : "from " + s.reference.waypoints_file)
       << ", t from " << format_number(w.t_begin_s(), 6) << " to " << format_number(w.t_end_s(), 6)
       << " s";
    if (s.reference.waypoints_speed_m_per_s > 0.0)
      os << ", timed by the arc length at " << format_number(s.reference.waypoints_speed_m_per_s, 6)
         << " m/s";
    if (w.has_theta()) os << ", heading from the theta column";
    os << ")";
  } else if (s.reference.type == PathType::kLine)
    os << "line (from (" << format_number(s.reference.line_x0_m, 6) << ", "
       << format_number(s.reference.line_y0_m, 6) << ") m along ("
       << format_number(s.reference.line_ux, 6) << ", " << format_number(s.reference.line_uy, 6)
       << ") at " << format_number(s.reference.line_speed_m_per_s, 6) << " m/s)";
  else
    os << (s.reference.type == PathType::kCircle ? "circle" : "lemniscate") << " (radius "
       << format_number(s.reference.radius_m, 6) << " m, rate "
       << format_number(s.reference.rate_rad_per_s, 6) << " rad/s)";
  if (s.disturbance && s.disturbance->time_s < s.simulation.duration_s) {
    const Phi& f = s.disturbance->factor;
    const bool uniform = (f.array() == f(0)).all();
    os << ", disturbance from t = " << format_number(s.disturbance->time_s, 6)
       << " s (plant phi × ";
    if (uniform) {
      os << format_number(f(0), 6);
    } else {
      for (int i = 0; i < 6; ++i) os << (i ? ", " : "[") << format_number(f(i), 6);
      os << "]";
    }
    os << ")";
  }
  if (s.robot.saturation)
    os << ", commands saturated at |u_ref| <= " << format_number(s.robot.saturation->u_max, 6)
       << " m/s and |w_ref| <= " << format_number(s.robot.saturation->w_max, 6) << " rad/s"
       << (s.controller.anti_windup ? ", anti-windup by conditional integration" : "");
  os << ".";
  return os.str();
}

/// Errors below this (m for lengths, rad for angles) count as settled.
constexpr double kSettledError = 0.01;

/// The first trace time from which every |q~_j| stays below kSettledError;
/// NaN if the last row is not below it (or there is no trace).
double settled_time(const SimulationResult& r) {
  double settled = std::numeric_limits<double>::quiet_NaN();
  for (const TraceSample& row : r.trace) {
    Eigen::VectorXd e = row.q_d - row.q;
    e(e.size() - 1) = wrap_angle(e(e.size() - 1));  // theta is q's last variable
    if (e.cwiseAbs().maxCoeff() >= kSettledError)
      settled = std::numeric_limits<double>::quiet_NaN();
    else if (std::isnan(settled))
      settled = row.t_s;
  }
  return settled;
}

}  // namespace

std::string simulate_report_table(const std::vector<SimulationResult>& runs) {
  std::ostringstream md;
  const std::vector<std::string>& names =
      runs.empty() ? SimulationResult{}.variables : runs.front().variables;
  const int n = static_cast<int>(names.size());
  const std::string sum = n == 6 ? "sum of the six" : "sum of the " + std::to_string(n);
  md << "| controller | status |";
  for (const std::string& name : names) md << " ISE " << name << " [" << ise_unit(name) << "] |";
  md << " " << sum << " | effort ∫\\|U_ref\\|² dt | settled [s] |\n|---|---|";
  for (int k = 0; k < n + 3; ++k) md << "---:|";
  md << "\n";
  for (const SimulationResult& r : runs) {
    md << "| " << r.controller << " | " << status_name(r.status) << " |";
    if (!r.ok()) {
      std::string message = r.message;  // a table cell: | would end it
      for (std::size_t at = message.find('|'); at != std::string::npos;
           at = message.find('|', at + 2))
        message.replace(at, 1, "\\|");
      md << " " << message << " |";
      for (int k = 0; k < n + 2; ++k) md << " |";
      md << "\n";
      continue;
    }
    for (int k = 0; k < n; ++k) md << " " << format_number(r.metrics.ise(k)) << " |";
    const double settled = settled_time(r);
    md << " " << format_number(r.metrics.ise.sum()) << " | " << format_number(r.metrics.effort)
       << " | " << (std::isnan(settled) ? std::string("not settled") : format_number(settled, 6))
       << " |\n";
  }
  md << "\nsettled: from this time on every |q~_j| stays below " << format_number(kSettledError)
     << (n == 6 && names[2] == "beta" ? " (m for d1, d2, xc, yc; rad for beta, theta)"
                                      : " (m for the lengths; rad for theta)")
     << " on the trace rows.\n";
  std::vector<const SimulationResult*> ok;
  for (const auto& r : runs)
    if (r.ok()) ok.push_back(&r);
  if (ok.size() > 1) {
    std::stable_sort(ok.begin(), ok.end(),
                     [](const SimulationResult* a, const SimulationResult* b) {
                       return a->metrics.ise.sum() < b->metrics.ise.sum();
                     });
    md << "\nRanked by the " << sum
       << " ISE (m² s and rad² s added as numbers, the tuning cost "
          "with "
          "unit weights): ";
    for (std::size_t i = 0; i < ok.size(); ++i)
      md << (i ? ", " : "") << ok[i]->controller << " " << format_number(ok[i]->metrics.ise.sum());
    md << ".\n";
  }
  return md.str();
}

void write_simulate_report(const std::string& label, const Scenario& scenario,
                           const std::vector<SimulationResult>& runs, ReportDirectory& dir,
                           const std::string& command, double trace_interval_s) {
  dir.build({"figures", "traces"}, [&](const std::filesystem::path& root) {
    write_atomically(root / "results.json", simulate_report_json(label, runs).dump(2) + "\n");
    std::vector<ReportRun> curves;
    for (const SimulationResult& r : runs) {
      std::ostringstream csv;
      write_trace_csv(csv, r);
      write_atomically(root / "traces" / (r.controller + ".csv"), csv.str());
      if (!r.trace.empty())
        curves.push_back(
            {r.controller + (r.ok() ? "" : " (" + std::string(status_name(r.status)) + ")"),
             cascade_color(r.controller), &r});
    }

    const bool sampled = scenario.simulation.sample_time_s.has_value();
    std::ostringstream md;
    md << "# Simulation report: " << label << "\n\n"
       << "Generated by `" << command << "`. " << scenario_summary(scenario)
       << " Figures drawn by gnuplot from "
       << "the traces in `traces/` ("
       << (sampled ? std::string("one row per sample")
                   : "one row every " + format_number(trace_interval_s, 6) + " s")
       << "); `results.json` holds "
       << "each run's `simulate --json` object.\n\n"
       << "## ISE\n\n"
       << simulate_report_table(runs) << "\n";
    if (!curves.empty() && scenario.reference.shape) {
      // N robots: the paths and the formation at four instants, and the
      // centroid; the errors and commands per variable and robot are in
      // traces/ (2N panels each would not read).
      dir.check_stop();
      render_figure(formation_figure(label, curves), root / "figures" / "formation");
      dir.check_stop();
      render_figure(centroid_path_figure(label, curves, "reference"),
                    root / "figures" / "centroid");
      md << "## Figures\n\n"
         << "![Robot paths and the formation at four instants](figures/formation.svg)\n\n"
         << "![Centroid path against the reference](figures/centroid.svg)\n\n"
         << "The errors of the " << runs.front().variables.size()
         << " variables and every robot's commands are in `traces/` (one column each).\n";
    } else if (!curves.empty()) {
      std::vector<double> markers;
      if (scenario.disturbance && scenario.disturbance->time_s > 0.0 &&
          scenario.disturbance->time_s < scenario.simulation.duration_s)
        markers.push_back(scenario.disturbance->time_s);
      dir.check_stop();
      render_figure(formation_error_figure(label, curves, markers), root / "figures" / "errors");
      dir.check_stop();
      render_figure(
          centroid_path_figure(label, curves,
                               scenario.reference.waypoints_file.empty()
                                   ? std::string("reference")
                                   : "reference (" + scenario.reference.waypoints_file + ")"),
          root / "figures" / "centroid");
      dir.check_stop();
      render_figure(command_figure(label, curves, markers), root / "figures" / "commands");
      md << "## Figures\n\n"
         << "![Formation errors q~ = q_d - q against time](figures/errors.svg)\n\n"
         << "![Centroid path against the reference](figures/centroid.svg)\n\n"
         << "![Commanded velocities U_ref as sent](figures/commands.svg)\n";
    }
    write_atomically(root / "report.md", md.str());
  });
}

}  // namespace formtune
