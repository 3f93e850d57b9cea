#include "formtune/formats/result_output.hpp"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

namespace formtune {

std::vector<std::string> trace_columns(const std::vector<std::string>& variables) {
  const int robots = static_cast<int>(variables.size()) / 2;
  std::vector<std::string> names = {"t"};
  for (const std::string& v : variables) names.push_back(v);
  for (const std::string& v : variables) names.push_back(v + "_d");
  for (int i = 1; i <= robots; ++i)
    for (const char* n : {"x", "y", "psi", "u", "w"}) names.push_back(n + std::to_string(i));
  for (const std::string c : {"_c", "_ref"})
    for (int i = 1; i <= robots; ++i)
      for (const char* channel : {"u", "w"}) {
        std::string name(channel);
        name.append(c).append(std::to_string(i));
        names.push_back(std::move(name));
      }
  return names;
}

nlohmann::json per_variable_json(const Eigen::Ref<const Eigen::VectorXd>& values,
                                 const std::vector<std::string>& names) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t k = 0; k < names.size(); ++k) j[names[k]] = values(static_cast<Eigen::Index>(k));
  return j;
}

nlohmann::json per_variable_json(const Eigen::Ref<const Eigen::VectorXd>& values) {
  return per_variable_json(
      values, std::vector<std::string>(std::begin(kFormationNames), std::end(kFormationNames)));
}

nlohmann::json simulation_json(const SimulationResult& r) {
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& s : r.final_robots) robots.push_back({s(0), s(1), s(2), s(3), s(4)});
  nlohmann::json q = nlohmann::json::array();
  for (Eigen::Index k = 0; k < r.final_q.size(); ++k) q.push_back(r.final_q(k));
  return {{"controller", r.controller},
          {"status", status_name(r.status)},
          {"mode", r.sampled ? "sampled" : "continuous"},
          {"ise", per_variable_json(r.metrics.ise, r.variables)},
          {"iae", per_variable_json(r.metrics.iae, r.variables)},
          {"itae", per_variable_json(r.metrics.itae, r.variables)},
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
  // q's variables (the triangle's six or the virtual structure's 2N), then
  // the N robots: the columns a robot-side replay reads (docs/formats.md §4).
  const Eigen::Index n = static_cast<Eigen::Index>(r.variables.size());
  const std::vector<std::string> columns = trace_columns(r.variables);
  for (std::size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << columns[c];
  out << "\n";
  out << std::setprecision(10);
  for (const TraceSample& s : r.trace) {
    out << s.t_s;
    for (Eigen::Index k = 0; k < n; ++k) out << "," << s.q(k);
    for (Eigen::Index k = 0; k < n; ++k) out << "," << s.q_d(k);
    for (const auto& robot : s.robots)
      for (int k = 0; k < 5; ++k) out << "," << robot(k);
    for (Eigen::Index k = 0; k < n; ++k) out << "," << s.U_c(k);
    for (Eigen::Index k = 0; k < n; ++k) out << "," << s.U_ref(k);
    out << "\n";
  }
}

}  // namespace formtune
