#include "formtune/formats/sweep_output.hpp"

#include "formtune/formats/result_output.hpp"
#include "formtune/formats/tuning_json.hpp"
#include "formtune/models/number_text.hpp"

namespace formtune {

namespace {

constexpr const char* kVariables[6] = {"d1", "d2", "beta", "xc", "yc", "theta"};

std::string csv_quoted(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

const tuning::SweepCell& cell_of(const tuning::SweepProblem& p, const tuning::SweepResult& r,
                                 std::size_t c, std::size_t k) {
  return r.cells[c * p.points.size() + k];
}

}  // namespace

void write_sweep_csv(std::ostream& out, const tuning::SweepProblem& p,
                     const tuning::SweepResult& r) {
  out << "controller," << p.parameter_name() << ",status";
  for (const char* v : kVariables) out << "," << v;
  out << ",ise_sum,effort,phi1,phi2,phi3,phi4,phi5,phi6,message\n";
  for (std::size_t c = 0; c < p.controllers.size(); ++c)
    for (std::size_t k = 0; k < p.points.size(); ++k) {
      const tuning::SweepCell& cell = cell_of(p, r, c, k);
      const bool ok = cell.status == SimulationStatus::kOk;
      out << p.controllers[c].label << "," << number_text(p.points[k].value) << ","
          << status_name(cell.status);
      for (int j = 0; j < 6; ++j) out << "," << (ok ? number_text(cell.metrics.ise(j)) : "");
      out << "," << (ok ? number_text(cell.metrics.ise.sum()) : "") << ","
          << (ok ? number_text(cell.metrics.effort) : "");
      for (int j = 0; j < 6; ++j) out << "," << number_text(p.points[k].phi(j));
      out << "," << csv_quoted(cell.message) << "\n";
    }
}

nlohmann::json sweep_json(const tuning::SweepProblem& p, const tuning::SweepResult& r) {
  nlohmann::json j;
  j["scenario"] = p.scenario_label;
  j["parameter"] = p.parameter_name();
  nlohmann::json values = nlohmann::json::array();
  for (const auto& pt : p.points) values.push_back(pt.value);
  j["values"] = values;
  j["controllers"] = nlohmann::json::array();
  for (std::size_t c = 0; c < p.controllers.size(); ++c) {
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t k = 0; k < p.points.size(); ++k) {
      const tuning::SweepCell& cell = cell_of(p, r, c, k);
      const bool ok = cell.status == SimulationStatus::kOk;
      rows.push_back(
          {{"value", p.points[k].value},
           {"status", status_name(cell.status)},
           {"ise", ok ? per_variable_json(cell.metrics.ise) : nlohmann::json(nullptr)},
           {"ise_sum", ok ? nlohmann::json(cell.metrics.ise.sum()) : nlohmann::json(nullptr)},
           {"effort", ok ? nlohmann::json(cell.metrics.effort) : nlohmann::json(nullptr)},
           {"message", cell.message}});
    }
    j["controllers"].push_back({{"controller", p.controllers[c].label}, {"rows", rows}});
  }
  j["failed"] = r.failed;
  j["seconds"] = r.seconds;
  return j;
}

}  // namespace formtune
