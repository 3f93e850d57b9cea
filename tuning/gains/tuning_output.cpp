#include "formtune/tuning/gains/tuning_output.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "formtune/simulation/result_output.hpp"

namespace formtune {

using tuning::TuningResult;

namespace {

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

std::string cost_text(const tuning::Evaluation& e) {
  if (e.interrupted) return "interrupted";
  if (e.ok) return format_number(e.cost);
  return std::string("failed (") + (e.failure ? status_name(*e.failure) : "?") + ")";
}

/// The tuned value(s) of a gain in the best point: a number (shared) or a list.
nlohmann::json gain_value_json(const TuningResult& r, const tuning::TunedGain& g) {
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t i = 0; i < r.variables.size(); ++i)
    if (r.variables[i].gain == g.name) list.push_back(r.best_values(static_cast<Eigen::Index>(i)));
  if (!g.per_component && list.size() == 1) return list[0];
  return list;
}

std::string aggregate_name(const tuning::TuningProblem& p) {
  return p.objective.aggregate == tuning::ScenarioAggregate::kSum ? "sum" : "max";
}

}  // namespace

std::string round_trip_number(double value) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  if (ec != std::errc()) return std::to_string(value);
  return std::string(buffer, end);
}

std::string bound_contacts_text(const TuningResult& r) {
  std::string text;
  for (const auto& c : r.at_bound)
    text += (text.empty() ? "" : ", ") + c.column + " = " + format_number(c.value) + " (" +
            (c.upper ? "upper " : "lower ") + format_number(c.bound) + ")";
  return text;
}

std::string bound_contacts_hint(const TuningResult& r) {
  // One key per gain and side, in the order found: tune.kV.upper, tune.k1.lower.
  std::vector<std::string> keys;
  for (const auto& c : r.at_bound) {
    std::string gain = c.column;
    for (const auto& v : r.variables)
      if (v.column == c.column) gain = v.gain;
    const std::string key = "tune." + gain + (c.upper ? ".upper" : ".lower");
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
  }
  std::string list;
  for (std::size_t i = 0; i < keys.size(); ++i)
    list += (i == 0 ? "" : i + 1 == keys.size() ? " and " : ", ") + keys[i];
  return "the optimum may lie outside the box: widen " + list + ", then tune again";
}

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
      os << round_trip_number(values.at(0));
    } else {
      os << "[";
      for (std::size_t k = 0; k < values.size(); ++k)
        os << (k ? ", " : "") << round_trip_number(values[k]);
      os << "]";
    }
    os << "\n";
  }
  return os.str();
}

std::optional<PlantSpread> plant_spread(const tuning::TuningProblem& problem) {
  if (!problem.robust || problem.scenarios.empty()) return std::nullopt;
  const std::vector<Phi> plants = tuning::draw_plants(problem).front();
  PlantSpread spread;
  spread.samples = static_cast<int>(plants.size());
  spread.nominal = problem.robust->from ? problem.robust->from->mean
                                        : problem.scenarios.front().scenario.robot.phi;
  spread.min = spread.max = plants.front();
  for (const Phi& phi : plants) {
    spread.min = spread.min.cwiseMin(phi);
    spread.max = spread.max.cwiseMax(phi);
  }
  return spread;
}

namespace {

/// (value - nominal) / |nominal| in percent, signed; "-" for a zero nominal.
std::string relative_text(double value, double nominal) {
  if (nominal == 0.0) return "-";
  std::ostringstream os;
  os << std::showpos << std::fixed << std::setprecision(1)
     << 100.0 * (value - nominal) / std::abs(nominal) << "%";
  return os.str();
}

std::string plants_source(const tuning::TuningProblem& problem) {
  const tuning::RobustOptions& r = *problem.robust;
  if (r.from)
    return "phi ~ Normal(phi, " +
           (r.inflate == 1.0 ? std::string() : format_number(r.inflate) + " x ") +
           "covariance) of " + r.from->source;
  return "phi_i x uniform [" + format_number(1.0 - r.phi_spread) + ", " +
         format_number(1.0 + r.phi_spread) + "] (phi_spread " + format_number(r.phi_spread) +
         ") on " + problem.scenarios.front().label + "'s phi";
}

}  // namespace

std::string plant_spread_text(const tuning::TuningProblem& problem, bool markdown) {
  const std::optional<PlantSpread> spread = plant_spread(problem);
  if (!spread) return {};
  std::ostringstream os;
  const std::string head = std::to_string(spread->samples) + " plant samples, " +
                           plants_source(problem) + ", the same for every gain vector";
  if (markdown) {
    os << "Robust plants: " << head << ". The drawn parameters span:\n\n"
       << "| parameter | nominal | min drawn | max drawn | min vs nominal | max vs nominal |\n"
       << "|---|---:|---:|---:|---:|---:|\n";
    for (int i = 0; i < 6; ++i)
      os << "| " << kPhiNames[i] << " | " << format_number(spread->nominal(i)) << " | "
         << format_number(spread->min(i)) << " | " << format_number(spread->max(i)) << " | "
         << relative_text(spread->min(i), spread->nominal(i)) << " | "
         << relative_text(spread->max(i), spread->nominal(i)) << " |\n";
    os << "\n";
    return os.str();
  }
  os << "robust plants   " << head << "\n";
  os << "                " << std::left << std::setw(8) << "" << std::right << std::setw(12)
     << "nominal" << std::setw(12) << "min drawn" << std::setw(12) << "max drawn"
     << "  " << std::setw(22) << "vs nominal"
     << "\n";
  for (int i = 0; i < 6; ++i)
    os << "                " << std::left << std::setw(8) << kPhiNames[i] << std::right
       << std::setw(12) << format_number(spread->nominal(i)) << std::setw(12)
       << format_number(spread->min(i)) << std::setw(12) << format_number(spread->max(i)) << "  "
       << std::setw(22)
       << relative_text(spread->min(i), spread->nominal(i)) + " .. " +
              relative_text(spread->max(i), spread->nominal(i))
       << "\n";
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
        {"initial", r.initial.ok ? nlohmann::json(r.initial.cost) : nlohmann::json(nullptr)},
        {"final", r.found ? nlohmann::json(r.best.cost) : nlohmann::json(nullptr)}};
    nlohmann::json ise = nlohmann::json::object(), initial_ise = nlohmann::json::object();
    for (std::size_t s = 0; s < problem.scenarios.size(); ++s) {
      if (r.found) ise[problem.scenarios[s].label] = per_variable_json(r.best.scenarios[s].ise);
      if (r.initial.ok)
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
    j["status"] = r.status();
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

void write_tuning_report(std::ostream& out, const std::string& source,
                         const tuning::TuningProblem& problem,
                         const std::vector<TuningResult>& results,
                         const std::string& history_path) {
  // The first column is the scenario's label and its weight, at most
  // kMaxLabel characters (longer ones end in "..."), and always two spaces
  // before the next column.
  constexpr std::size_t kMaxLabel = 40;
  std::vector<std::string> labels;
  std::size_t label_width = 12;
  for (const auto& ws : problem.scenarios) {
    std::string label = ws.label;
    if (ws.weight != 1.0) label += " x" + format_number(ws.weight);
    if (label.size() > kMaxLabel) {
      std::size_t cut = kMaxLabel - 3;
      while (cut > 0 && (static_cast<unsigned char>(label[cut]) & 0xC0) == 0x80)
        --cut;  // not inside a UTF-8 character
      label = label.substr(0, cut) + "...";
    }
    label_width = std::max(label_width, label.size() + 2);
    labels.push_back(std::move(label));
  }
  for (const TuningResult& r : results) {
    out << "formtune tune " << source << ": " << r.controller << ", " << r.variables.size()
        << " tuned value" << (r.variables.size() == 1 ? "" : "s");
    if (!r.variables.empty()) {
      out << " (";
      for (std::size_t i = 0; i < r.variables.size(); ++i)
        out << (i ? ", " : "") << r.variables[i].column;
      out << ")";
    }
    out << ", " << problem.scenarios.size() << " scenario"
        << (problem.scenarios.size() == 1 ? "" : "s");
    if (problem.robust)
      out << " x " << problem.robust->samples << " plant samples ("
          << (problem.robust->aggregate == tuning::SampleAggregate::kMean ? "mean" : "max") << ")";
    out << " — " << r.status() << "\n\n";

    // Cost and ISE per scenario, initial and tuned.
    out << std::left << std::setw(static_cast<int>(label_width)) << "scenario" << std::setw(9)
        << "gains" << std::right << std::setw(12) << "cost";
    for (const char* n : kFormationNames) out << std::setw(12) << n;
    out << "\n";
    for (std::size_t s = 0; s < problem.scenarios.size(); ++s) {
      const std::string& label = labels[s];
      auto row = [&](const std::string& first, const char* which, const tuning::Evaluation& e,
                     bool ok) {
        out << std::left << std::setw(static_cast<int>(label_width)) << first << std::setw(9)
            << which << std::right;
        if (!ok) {
          out << std::setw(12) << (e.interrupted ? "interrupted" : "failed") << "\n";
          return;
        }
        out << std::setw(12) << format_number(e.scenarios[s].cost);
        for (int k = 0; k < 6; ++k) out << std::setw(12) << format_number(e.scenarios[s].ise(k));
        out << "\n";
      };
      row(label, "initial", r.initial, r.initial.ok);
      if (!r.variables.empty()) row("", "tuned", r.best, r.found);
    }
    out << "\ntotal (" << aggregate_name(problem) << ")  initial " << cost_text(r.initial);
    if (r.found && !r.variables.empty()) {
      out << "   tuned " << format_number(r.best.cost);
      if (r.initial.ok && r.initial.cost > 0.0)
        out << "   (" << std::showpos << std::fixed << std::setprecision(1)
            << 100.0 * (r.best.cost / r.initial.cost - 1.0) << "%" << std::noshowpos
            << std::defaultfloat << std::setprecision(6) << ")";
    }
    out << "\n";
    if (problem.robust) {
      out << "(ISE: mean over the plant samples)\n";
      // The plants are the same for every cascade: shown once.
      if (&r == &results.front()) out << "\n" << plant_spread_text(problem, false);
    }

    if (!r.stages.empty()) {
      out << "\nstage  algorithm        NLopt status        evaluations   best cost\n";
      for (const auto& st : r.stages) {
        out << std::left << std::setw(7) << tuning::stage_label(st) << std::setw(17) << st.algorithm
            << std::setw(20) << st.status << std::right << std::setw(11) << st.evaluations
            << std::setw(12) << (std::isfinite(st.best_cost) ? format_number(st.best_cost) : "-")
            << "\n";
      }
    }
    out << "\nevaluations     " << r.evaluations << " of " << r.max_evaluations << " in "
        << std::fixed << std::setprecision(1) << r.seconds << std::defaultfloat
        << std::setprecision(6) << " s";
    if (r.gradient_evaluations > 0) out << " (and " << r.gradient_evaluations << " gradients)";
    out << ", failed " << r.failed_evaluations();
    if (r.failed_evaluations() > 0) {
      out << " (";
      bool first = true;
      for (std::size_t k = 0; k < tuning::kFailureReasons.size(); ++k)
        if (r.failures[k] > 0) {
          out << (first ? "" : ", ") << status_name(tuning::kFailureReasons[k]) << " "
              << r.failures[k];
          first = false;
        }
      out << "; penalty P0 = " << format_number(r.penalty_base) << ")";
    }
    out << "\n";
    if (!history_path.empty()) out << "history         " << history_path << "\n";
    if (!r.at_bound.empty())
      out << "at a bound      " << bound_contacts_text(r) << "\n                ("
          << bound_contacts_hint(r) << ")\n";
    if (r.found && !r.variables.empty()) {
      out << "\ntuned gains (paste under controller.gains; the others keep the scenario's "
             "values):\n"
          << "  gains:\n"
          << gains_yaml_block(r, 4);
    } else if (!r.variables.empty() && r.interrupted) {
      out << "\ninterrupted before a tuned point succeeded\n";
    } else if (!r.variables.empty()) {
      out << "\nno tuned point succeeded: every simulation failed\n";
    }
    out << "\n";
  }

  if (results.size() > 1) {
    out << "ranking by tuned cost (" << aggregate_name(problem) << " over the scenarios)\n\n";
    out << std::left << std::setw(6) << "rank" << std::setw(12) << "controller" << std::right
        << std::setw(14) << "tuned cost" << std::setw(16) << "initial cost" << std::setw(10)
        << "change"
        << "   status\n";
    int rank = 0;
    for (const std::string& name : tuning::ranking(results)) {
      const TuningResult* r = nullptr;
      for (const auto& x : results)
        if (x.controller == name) r = &x;
      ++rank;
      out << std::left << std::setw(6) << rank << std::setw(12) << name << std::right
          << std::setw(14) << (r->found ? format_number(r->best.cost) : "failed") << std::setw(16)
          << (r->initial.ok ? format_number(r->initial.cost) : "failed");
      std::string change = "-";
      if (r->found && r->initial.ok && r->initial.cost > 0.0) {
        std::ostringstream os;
        os << std::showpos << std::fixed << std::setprecision(1)
           << 100.0 * (r->best.cost / r->initial.cost - 1.0) << "%";
        change = os.str();
      }
      out << std::setw(10) << change << "   " << r->status() << "\n";
    }
    if (results.size() < problem.cascades.size())
      out << "(interrupted: " << problem.cascades.size() - results.size()
          << " cascade(s) not tuned)\n";
  }
}

}  // namespace formtune
