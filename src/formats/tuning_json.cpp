#include "formtune/formats/tuning_json.hpp"

#include <cmath>
#include <sstream>

#include "formtune/formats/result_output.hpp"
#include "formtune/models/number_text.hpp"
#include "formtune/tuning/gains/cost.hpp"

namespace formtune {

using tuning::TuningResult;

namespace {

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

/// The tuned value(s) of a gain in the best point: a number (shared) or a list.
nlohmann::json gain_value_json(const TuningResult& r, const tuning::TunedGain& g) {
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t i = 0; i < r.variables.size(); ++i)
    if (r.variables[i].gain == g.name) list.push_back(r.best_values(static_cast<Eigen::Index>(i)));
  if (!g.per_component && list.size() == 1) return list[0];
  return list;
}

}  // namespace

std::string gains_yaml_block(const TuningResult& r, int indent) {
  std::ostringstream os;
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  for (const auto& g : r.gains) {
    os << pad << g.name << ": ";
    std::vector<double> values;
    for (std::size_t i = 0; i < r.variables.size(); ++i)
      if (r.variables[i].gain == g.name)
        values.push_back(r.best_values(static_cast<Eigen::Index>(i)));
    if (!g.per_component) {
      os << number_text(values.at(0));
    } else {
      os << "[";
      for (std::size_t k = 0; k < values.size(); ++k)
        os << (k ? ", " : "") << number_text(values[k]);
      os << "]";
    }
    os << "\n";
  }
  return os.str();
}

nlohmann::json tuning_json(const tuning::TuningProblem& problem,
                           const std::vector<TuningResult>& results,
                           const std::string& history_path) {
  nlohmann::json out;
  out["results"] = nlohmann::json::array();
  for (const TuningResult& r : results) {
    nlohmann::json j;
    j["controller"] = r.controller;
    nlohmann::json gains = nlohmann::json::object();
    if (r.found)
      for (const auto& g : r.gains) gains[g.name] = gain_value_json(r, g);
    j["gains"] = gains;
    j["cost"] = {
        {"initial", r.initial.ok() ? nlohmann::json(r.initial.cost) : nlohmann::json(nullptr)},
        {"final", r.found ? nlohmann::json(r.best.cost) : nlohmann::json(nullptr)}};
    nlohmann::json ise = nlohmann::json::object(), initial_ise = nlohmann::json::object();
    for (std::size_t s = 0; s < problem.scenarios.size(); ++s) {
      if (r.found) ise[problem.scenarios[s].label] = per_variable_json(r.best.scenarios[s].ise);
      if (r.initial.ok())
        initial_ise[problem.scenarios[s].label] = per_variable_json(r.initial.scenarios[s].ise);
    }
    j["ise"] = ise;
    j["initial_ise"] = initial_ise;
    j["evaluations"] = r.evaluations;
    // Gradient algorithms (LD_*): the sensitivity runs, one set per gradient.
    if (r.gradient_evaluations > 0) j["gradient_evaluations"] = r.gradient_evaluations;
    j["max_evaluations"] = r.max_evaluations;
    nlohmann::json failed = nlohmann::json::object();
    for (std::size_t k = 0; k < tuning::kFailureReasons.size(); ++k)
      failed[status_name(tuning::kFailureReasons[k])] = r.failures[k];
    j["failed_evaluations"] = failed;
    j["status"] = status_name(r.status);
    nlohmann::json at_bound = nlohmann::json::array();
    for (const auto& c : r.at_bound) at_bound.push_back(c.column);
    j["at_bound"] = at_bound;
    nlohmann::json stages = nlohmann::json::array();
    for (const auto& st : r.stages) {
      // A multistart stage is one entry per start (start 1, 2, …; else 0).
      stages.push_back({{"algorithm", st.algorithm},
                        {"stage", st.stage},
                        {"start", st.start},
                        {"status", st.status},
                        {"evaluations", st.evaluations},
                        {"best_cost", number_or_null(st.best_cost)}});
    }
    j["stages"] = stages;
    j["seconds"] = r.seconds;
    j["history"] = history_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(history_path);
    out["results"].push_back(j);
  }
  out["ranking"] = tuning::ranking(results);
  if (const std::optional<PlantSpread> spread = plant_spread(problem)) {
    const tuning::RobustOptions& r = *problem.robust;
    nlohmann::json plants = {{"samples", spread->samples}};
    if (r.from) {
      plants["from"] = r.from->source;
      plants["inflate"] = r.inflate;
    } else {
      plants["phi_spread"] = r.phi_spread;
    }
    for (int i = 0; i < 6; ++i)
      plants["phi"][kPhiNames[i]] = {
          {"nominal", spread->nominal(i)}, {"min", spread->min(i)}, {"max", spread->max(i)}};
    out["plants"] = plants;
  }
  return out;
}

}  // namespace formtune
