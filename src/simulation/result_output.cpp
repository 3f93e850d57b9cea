#include "formtune/simulation/result_output.hpp"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

namespace formtune {

nlohmann::json per_variable_json(const Vec6& values) {
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < 6; ++k) j[kFormationNames[k]] = values(k);
  return j;
}

nlohmann::json simulation_json(const SimulationResult& r) {
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& s : r.final_robots) robots.push_back({s(0), s(1), s(2), s(3), s(4)});
  nlohmann::json q = nlohmann::json::array();
  for (int k = 0; k < 6; ++k) q.push_back(r.final_q(k));
  return {{"controller", r.controller},
          {"status", status_name(r.status)},
          {"mode", r.sampled ? "sampled" : "continuous"},
          {"ise", per_variable_json(r.metrics.ise)},
          {"iae", per_variable_json(r.metrics.iae)},
          {"itae", per_variable_json(r.metrics.itae)},
          {"effort", r.metrics.effort},
          {"final", {{"t", r.final_time_s}, {"q", q}, {"robots", robots}}},
          {"solver",
           {{"steps", r.steps}, {"rhs_evaluations", r.rhs_evaluations}, {"restarts", r.restarts}}}};
}

nlohmann::json simulation_failure_json(const SimulationResult& r) {
  return {{"controller", r.controller},
          {"status", status_name(r.status)},
          {"mode", r.sampled ? "sampled" : "continuous"},
          {"t", std::isfinite(r.failure_time_s) ? nlohmann::json(r.failure_time_s)
                                                : nlohmann::json(nullptr)},
          {"message", r.message},
          {"solver",
           {{"steps", r.steps}, {"rhs_evaluations", r.rhs_evaluations}, {"restarts", r.restarts}}}};
}

std::string format_number(double value, int significant) {
  char buf[64];
  const double a = std::abs(value);
  if (value != 0.0 && (a >= 1e6 || a < 1e-3))
    std::snprintf(buf, sizeof buf, "%.*e", significant - 1, value);
  else
    std::snprintf(buf, sizeof buf, "%.*g", significant, value);
  return buf;
}

void write_simulation_table(std::ostream& out, const std::string& source,
                            const SimulationResult& r) {
  out << "formtune simulate " << source << ": " << r.controller << ", "
      << (r.sampled ? "sampled" : "continuous") << " mode, " << format_number(r.final_time_s, 6)
      << " s\n\n";
  out << std::left << std::setw(8) << "metric";
  for (const char* name : kFormationNames) out << std::right << std::setw(12) << name;
  out << "\n";
  auto row = [&](const char* name, const Vec6& v) {
    out << std::left << std::setw(8) << name;
    for (int k = 0; k < 6; ++k) out << std::right << std::setw(12) << format_number(v(k));
    out << "\n";
  };
  row("ISE", r.metrics.ise);
  row("IAE", r.metrics.iae);
  row("ITAE", r.metrics.itae);
  out << "\ncontrol effort  ∫|U_ref|² dt = " << format_number(r.metrics.effort, 6) << "\n";
  out << "final q         [";
  for (int k = 0; k < 6; ++k) out << (k ? ", " : "") << format_number(r.final_q(k), 6);
  out << "]\n";
  for (int i = 0; i < 3; ++i) {
    const auto& s = r.final_robots[i];
    out << "robot " << i + 1 << "         x = " << format_number(s(0), 6)
        << "  y = " << format_number(s(1), 6) << "  psi = " << format_number(s(2), 6)
        << "  u = " << format_number(s(3), 6) << "  w = " << format_number(s(4), 6) << "\n";
  }
  out << "solver          " << r.steps << " steps, " << r.rhs_evaluations
      << " right-hand-side evaluations, " << r.restarts << " (re)starts\n";
}

void write_trace_csv(std::ostream& out, const SimulationResult& r) {
  out << "t";
  for (const char* n : kFormationNames) out << "," << n;
  for (const char* n : kFormationNames) out << "," << n << "_d";
  for (int i = 1; i <= 3; ++i)
    for (const char* n : {"x", "y", "psi", "u", "w"}) out << "," << n << i;
  for (int i = 1; i <= 3; ++i) out << ",u_c" << i << ",w_c" << i;
  for (int i = 1; i <= 3; ++i) out << ",u_ref" << i << ",w_ref" << i;
  out << "\n";
  out << std::setprecision(10);
  for (const TraceSample& s : r.trace) {
    out << s.t_s;
    for (int k = 0; k < 6; ++k) out << "," << s.q(k);
    for (int k = 0; k < 6; ++k) out << "," << s.q_d(k);
    for (const auto& robot : s.robots)
      for (int k = 0; k < 5; ++k) out << "," << robot(k);
    for (int k = 0; k < 6; ++k) out << "," << s.U_c(k);
    for (int k = 0; k < 6; ++k) out << "," << s.U_ref(k);
    out << "\n";
  }
}

}  // namespace formtune
