#include "formtune/formats/result_output.hpp"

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

nlohmann::json simulate_report_json(const std::string& label,
                                    const std::vector<SimulationResult>& runs) {
  nlohmann::json results = nlohmann::json::array();
  // A failed run has no metrics or final state to speak of (the run ended
  // early): its object is the failure one, status, time and message.
  for (const SimulationResult& r : runs) {
    if (!r.ok()) {
      results.push_back(simulation_failure_json(r));
      continue;
    }
    nlohmann::json j = simulation_json(r);
    j["status"] = status_name(r.status);
    results.push_back(std::move(j));
  }
  return {{"scenario", label}, {"results", results}};
}

nlohmann::json study_json(const std::vector<ExperimentRun>& runs) {
  nlohmann::json json = {{"experiments", nlohmann::json::object()}};
  for (const auto& run : runs) {
    nlohmann::json entry = {{"ise", per_variable_json(run.result.metrics.ise)},
                            {"status", status_name(run.result.status)}};
    if (!run.result.ok()) entry["message"] = run.result.message;
    if (const auto paper = paper_ise(run.experiment, run.controller))
      entry["paper_ise"] = per_variable_json(*paper);
    json["experiments"][run.experiment][run.controller] = entry;
  }
  return json;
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
