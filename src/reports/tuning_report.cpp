#include "formtune/reports/tuning_report.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/result_output.hpp"
#include "formtune/formats/tuning_json.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/reports/plot.hpp"
#include "formtune/reports/report_directory.hpp"
#include "formtune/tuning/gains/cost.hpp"

namespace formtune {

using tuning::TuningResult;

namespace {

std::string cost_text(const tuning::Evaluation& e) {
  if (e.status == SimulationStatus::kInterrupted) return "interrupted";
  if (e.ok()) return format_number(e.cost);
  return std::string("failed (") + status_name(e.status) + ")";
}

std::string aggregate_name(const tuning::TuningProblem& p) {
  return p.objective.aggregate == tuning::ScenarioAggregate::kSum ? "sum" : "max";
}

}  // namespace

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
    out << " — " << status_name(r.status) << "\n\n";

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
          out << std::setw(12)
              << (e.status == SimulationStatus::kInterrupted ? "interrupted" : "failed") << "\n";
          return;
        }
        out << std::setw(12) << format_number(e.scenarios[s].cost);
        for (int k = 0; k < 6; ++k) out << std::setw(12) << format_number(e.scenarios[s].ise(k));
        out << "\n";
      };
      row(label, "initial", r.initial, r.initial.ok());
      if (!r.variables.empty()) row("", "tuned", r.best, r.found);
    }
    out << "\ntotal (" << aggregate_name(problem) << ")  initial " << cost_text(r.initial);
    if (r.found && !r.variables.empty()) {
      out << "   tuned " << format_number(r.best.cost);
      if (r.initial.ok() && r.initial.cost > 0.0)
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
    } else if (!r.variables.empty() && r.status == tuning::TuningStatus::kInterrupted) {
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
          << (r->initial.ok() ? format_number(r->initial.cost) : "failed");
      std::string change = "-";
      if (r->found && r->initial.ok() && r->initial.cost > 0.0) {
        std::ostringstream os;
        os << std::showpos << std::fixed << std::setprecision(1)
           << 100.0 * (r->best.cost / r->initial.cost - 1.0) << "%";
        change = os.str();
      }
      out << std::setw(10) << change << "   " << status_name(r->status) << "\n";
    }
    if (results.size() < problem.cascades.size())
      out << "(interrupted: " << problem.cascades.size() - results.size()
          << " cascade(s) not tuned)\n";
  }
}

namespace {

std::string percent_change(double initial, double tuned) {
  std::ostringstream os;
  os << std::showpos << std::fixed << std::setprecision(1) << 100.0 * (tuned / initial - 1.0)
     << " %";
  return os.str();
}

/// A file-name-safe form of a scenario label (a preset name or a path).
std::string file_safe(const std::string& text) {
  std::string out;
  for (char c : text) {
    const bool keep = std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
    out += keep ? c : '_';
  }
  return out.empty() ? std::string("scenario") : out;
}

const char* kErrorLabels[6] = {"d1 error [m]", "d2 error [m]", "beta error [rad]",
                               "xc error [m]", "yc error [m]", "theta error [rad]"};

/// The convergence panel of one cascade.
PlotPanel convergence_panel(const TuningResult& r, const std::vector<HistoryPoint>& history) {
  PlotPanel panel;
  panel.title = r.controller + " (" + status_name(r.status) + ")";
  panel.xlabel = "evaluation";
  panel.ylabel = "cost C(g)";
  panel.log_y = true;
  panel.marker_label = "stage start";
  std::vector<const HistoryPoint*> rows;
  for (const auto& h : history)
    if (h.controller == r.controller) rows.push_back(&h);
  std::stable_sort(rows.begin(), rows.end(), [](const HistoryPoint* a, const HistoryPoint* b) {
    return a->evaluation < b->evaluation;
  });

  PlotSeries evaluated;
  evaluated.title = "evaluations (ok)";
  evaluated.style = "points pt 7 ps 0.4 lc rgb 'gray50'";
  for (const auto* h : rows)
    if (h->ok && std::isfinite(h->cost) && h->cost > 0.0) {
      evaluated.x.push_back(h->evaluation + 1);
      evaluated.y.push_back(h->cost);
    }
  panel.series.push_back(std::move(evaluated));

  if (r.initial.ok() && r.initial.cost > 0.0 && !rows.empty()) {
    PlotSeries initial;
    initial.title = "initial gains";
    initial.style = "lines dt 3 lw 2 lc rgb '#555555'";
    initial.x = {1.0, static_cast<double>(rows.back()->evaluation + 1)};
    initial.y = {r.initial.cost, r.initial.cost};
    panel.series.push_back(std::move(initial));
  }

  // The best cost so far, one series per stage (each continues the previous
  // stage's best). Stage 0 (initial, start) only feeds the running best.
  double best = std::numeric_limits<double>::infinity();
  std::map<int, PlotSeries> stages;
  for (const auto* h : rows) {
    if (h->ok && std::isfinite(h->cost) && (h->has_values || h->algorithm != "initial"))
      best = std::min(best, h->cost);
    if (h->stage < 1) continue;
    auto [it, added] = stages.try_emplace(h->stage);
    if (added) {
      it->second.title = "best: " + std::to_string(h->stage) + " " + h->algorithm;
      it->second.style = "steps lw 2";
      panel.vertical_markers.push_back(h->evaluation + 0.5);
    }
    if (std::isfinite(best) && best > 0.0) {
      it->second.x.push_back(h->evaluation + 1);
      it->second.y.push_back(best);
    }
  }
  for (auto& [stage, s] : stages) panel.series.push_back(std::move(s));
  return panel;
}

/// The six formation errors of each run, one series per run.
Figure error_figure(const std::string& title, const std::vector<std::string>& names,
                    const std::vector<const SimulationResult*>& runs, const Scenario& scenario) {
  Figure fig;
  fig.title = title;
  fig.columns = 2;
  fig.height_px = 900;
  for (int k = 0; k < 6; ++k) {
    PlotPanel panel;
    panel.title = std::string("error of ") + kFormationNames[k];
    panel.xlabel = "t [s]";
    panel.ylabel = kErrorLabels[k];
    if (scenario.disturbance && scenario.disturbance->time_s < scenario.simulation.duration_s) {
      panel.vertical_markers = {scenario.disturbance->time_s};
      panel.marker_label = "disturbance";
    }
    for (std::size_t i = 0; i < runs.size(); ++i) {
      PlotSeries s;
      s.title = names[i];
      for (const auto& row : runs[i]->trace) {
        s.x.push_back(row.t_s);
        const double e = row.q_d(k) - row.q(k);
        s.y.push_back(k == kTheta ? wrap_angle(e) : e);
      }
      panel.series.push_back(std::move(s));
    }
    fig.panels.push_back(std::move(panel));
  }
  return fig;
}

Figure ranking_figure(const std::vector<TuningResult>& results) {
  Figure fig;
  fig.title = "Cascades ranked by tuned cost";
  fig.width_px = 900;
  fig.height_px = 600;
  PlotPanel panel;
  panel.title = "initial (scenario gains) and tuned cost, best first";
  panel.xlabel = "cascade";
  panel.ylabel = "cost C(g)";
  panel.box_width = 0.4;
  // Bars from zero on a linear axis, so that a bar's length is its cost; the
  // value is printed on each bar, so short ones still read.
  panel.y_from_zero = true;
  PlotSeries initial, tuned, initial_values, tuned_values;
  initial.title = "initial gains";
  tuned.title = "tuned gains";
  initial.style = tuned.style = "boxes fs solid 0.6";
  initial_values.style = tuned_values.style = "labels center offset 0,0.8 tc rgb 'black'";
  int position = 0;
  for (const std::string& name : tuning::ranking(results)) {
    const TuningResult* r = nullptr;
    for (const auto& x : results)
      if (x.controller == name) r = &x;
    ++position;
    panel.xtic_labels.emplace_back(position, name);
    if (r->initial.ok() && r->initial.cost > 0.0) {
      initial.x.push_back(position - 0.2);
      initial.y.push_back(r->initial.cost);
    }
    if (r->found && r->best.cost > 0.0) {
      tuned.x.push_back(position + 0.2);
      tuned.y.push_back(r->best.cost);
    }
  }
  for (auto [bars, values] :
       {std::pair{&initial, &initial_values}, std::pair{&tuned, &tuned_values}}) {
    values->x = bars->x;
    values->y = bars->y;
    for (double y : bars->y) values->labels.push_back(format_number(y, 3));
  }
  panel.series.push_back(std::move(initial));
  panel.series.push_back(std::move(tuned));
  panel.series.push_back(std::move(initial_values));
  panel.series.push_back(std::move(tuned_values));
  fig.panels.push_back(std::move(panel));
  return fig;
}

void markdown_result(std::ostream& md, const tuning::TuningProblem& problem,
                     const TuningResult& r) {
  md << "## " << r.controller << " — " << status_name(r.status) << "\n\n";
  md << r.variables.size() << " tuned value" << (r.variables.size() == 1 ? "" : "s");
  if (!r.variables.empty()) {
    md << " (";
    for (std::size_t i = 0; i < r.variables.size(); ++i)
      md << (i ? ", " : "") << "`" << r.variables[i].column << "`";
    md << ")";
  }
  md << ", " << problem.scenarios.size() << " scenario"
     << (problem.scenarios.size() == 1 ? "" : "s");
  if (problem.robust)
    md << " × " << problem.robust->samples << " plant samples ("
       << (problem.robust->aggregate == tuning::SampleAggregate::kMean ? "mean" : "max")
       << "; the ISE is the mean over the samples)";
  md << ".\n\n| scenario | gains | cost |";
  for (const char* n : kFormationNames) md << " ISE " << n << " |";
  md << "\n|---|---|---:|";
  for (int k = 0; k < 6; ++k) md << "---:|";
  md << "\n";
  for (std::size_t s = 0; s < problem.scenarios.size(); ++s) {
    std::string label = problem.scenarios[s].label;
    if (problem.scenarios[s].weight != 1.0)
      label += " ×" + format_number(problem.scenarios[s].weight);
    auto row = [&](const std::string& first, const char* which, const tuning::Evaluation& e,
                   bool ok) {
      md << "| " << first << " | " << which << " |";
      if (!ok || s >= e.scenarios.size()) {
        md << " failed |";
        for (int k = 0; k < 6; ++k) md << " |";
        md << "\n";
        return;
      }
      md << " " << format_number(e.scenarios[s].cost) << " |";
      for (int k = 0; k < 6; ++k) md << " " << format_number(e.scenarios[s].ise(k)) << " |";
      md << "\n";
    };
    row(label, "initial", r.initial, r.initial.ok());
    if (!r.variables.empty()) row("", "tuned", r.best, r.found);
  }
  const std::string aggregate =
      problem.objective.aggregate == tuning::ScenarioAggregate::kSum ? "sum" : "max";
  md << "\nTotal (" << aggregate << "): initial "
     << (r.initial.ok() ? format_number(r.initial.cost) : std::string("failed"));
  if (r.found && !r.variables.empty()) {
    md << ", tuned " << format_number(r.best.cost);
    if (r.initial.ok() && r.initial.cost > 0.0)
      md << " (" << percent_change(r.initial.cost, r.best.cost) << ")";
  }
  md << ".\n\n";
  if (!r.stages.empty()) {
    md << "| stage | algorithm | NLopt status | evaluations | best cost "
          "|\n|---:|---|---|---:|---:|\n";
    for (const auto& st : r.stages) {
      md << "| " << tuning::stage_label(st) << " | " << st.algorithm << " | " << st.status << " | "
         << st.evaluations << " | "
         << (std::isfinite(st.best_cost) ? format_number(st.best_cost) : "-") << " |\n";
    }
    md << "\n";
  }
  md << r.evaluations << " evaluations of " << r.max_evaluations << " in " << std::fixed
     << std::setprecision(1) << r.seconds << std::defaultfloat << std::setprecision(6) << " s, "
     << r.failed_evaluations() << " failed";
  if (r.failed_evaluations() > 0) {
    md << " (";
    bool first = true;
    for (std::size_t k = 0; k < tuning::kFailureReasons.size(); ++k)
      if (r.failures[k] > 0) {
        md << (first ? "" : ", ") << status_name(tuning::kFailureReasons[k]) << " "
           << r.failures[k];
        first = false;
      }
    md << "; penalty P0 = " << format_number(r.penalty_base) << ")";
  }
  md << ".\n\n";
  if (!r.at_bound.empty())
    md << "**At a bound:** " << bound_contacts_text(r) << " — " << bound_contacts_hint(r)
       << " (docs/tuning.md, \"Gains on the bounds\").\n\n";
  if (r.found && !r.variables.empty())
    md << "Tuned gains (paste under `controller.gains`; the others keep the scenario's values):\n\n"
       << "```yaml\ngains:\n"
       << gains_yaml_block(r, 2) << "```\n\n";
  else if (!r.variables.empty())
    md << "No tuned point succeeded: every simulation failed.\n\n";
}

}  // namespace

namespace {

void write_tuning_report_files(const ReportDirectory& dir, const std::filesystem::path& root,
                               const std::string& source, const tuning::TuningProblem& problem,
                               const std::vector<TuningResult>& results,
                               const std::vector<HistoryPoint>& history,
                               const std::string& history_path) {
  // Each file is replaced whole (formats/atomic_file.hpp); report.md last.
  io::write_file_atomically(root / "results.json", "results", [&](std::ostream& out) {
    out << tuning_json(problem, results, history_path).dump(2) << "\n";
  });

  io::AtomicFile report(root / "report.md", "report");
  std::ostream& md = report.stream();
  md << "# Gain tuning: " << source << "\n\n"
     << "Generated by `formtune tune " << source << " --report " << dir.path().string() << "`. "
     << "Cost = the "
     << (problem.objective.aggregate == tuning::ScenarioAggregate::kSum ? "sum" : "max")
     << " over the scenarios of weight × (Σ_j w_j ISE_j";
  if (problem.objective.effort > 0.0)
    md << " + " << format_number(problem.objective.effort) << " × effort";
  md << ")";
  if (problem.robust)
    md << ", each scenario's term over " << problem.robust->samples << " plant samples";
  md << "; \"initial\" is the scenarios' own gains. Every evaluation is in "
     << (history_path.empty() ? std::string("the history CSV") : "`" + history_path + "`")
     << "; `results.json` is the `--json` output. Figures by gnuplot (SVG and PNG, with their "
        "scripts and data).\n\n";
  md << plant_spread_text(problem, true);

  // Convergence: one panel per cascade that tuned something.
  Figure convergence;
  convergence.title = "Best cost against evaluations, " + source;
  std::size_t tuned_cascades = 0;
  for (const auto& r : results) {
    const bool in_history = std::any_of(history.begin(), history.end(), [&](const HistoryPoint& h) {
      return h.controller == r.controller;
    });
    if (!r.variables.empty() && in_history) {
      convergence.panels.push_back(convergence_panel(r, history));
      ++tuned_cascades;
    }
  }
  convergence.columns = tuned_cascades > 1 ? 2 : 1;
  convergence.width_px = tuned_cascades > 1 ? 1400 : 1100;
  convergence.height_px =
      tuned_cascades > 2 ? 350 * static_cast<int>((tuned_cascades + 1) / 2) : 650;
  dir.check_stop();
  if (!convergence.panels.empty()) render_figure(convergence, root / "figures" / "convergence");

  if (results.size() > 1) {
    md << "## Ranking\n\n| rank | controller | tuned cost | initial cost | change | status |\n"
       << "|---:|---|---:|---:|---:|---|\n";
    int rank = 0;
    for (const std::string& name : tuning::ranking(results)) {
      const TuningResult* r = nullptr;
      for (const auto& x : results)
        if (x.controller == name) r = &x;
      md << "| " << ++rank << " | " << name << " | "
         << (r->found ? format_number(r->best.cost) : "failed") << " | "
         << (r->initial.ok() ? format_number(r->initial.cost) : "failed") << " | "
         << (r->found && r->initial.ok() && r->initial.cost > 0.0
                 ? percent_change(r->initial.cost, r->best.cost)
                 : "-")
         << " | " << status_name(r->status) << " |\n";
    }
    if (results.size() < problem.cascades.size())
      md << "\n(interrupted: " << problem.cascades.size() - results.size()
         << " cascade(s) not tuned)\n";
    dir.check_stop();
    render_figure(ranking_figure(results), root / "figures" / "ranking");
    md << "\n![Ranking: initial and tuned cost per cascade](figures/ranking.svg)\n\n";
  }
  if (!convergence.panels.empty())
    md << "## Convergence\n\nThe best cost so far against the evaluations, one line per NLopt "
          "stage "
          "(dashed: a stage starts), every successful evaluation as a dot (penalized ones are left "
          "out), and the cost with the scenarios' own gains.\n\n"
       << "![Convergence of the best cost](figures/convergence.svg)\n\n";

  // Scenario file stems: labels made file-safe, repeats numbered.
  std::vector<std::string> stems;
  std::set<std::string> used;
  for (const auto& ws : problem.scenarios) {
    std::string stem = file_safe(ws.label);
    for (int n = 2; used.count(stem); ++n) stem = file_safe(ws.label) + "-" + std::to_string(n);
    used.insert(stem);
    stems.push_back(stem);
  }

  for (const TuningResult& r : results) {
    markdown_result(md, problem, r);
    if (r.variables.empty()) continue;
    for (std::size_t s = 0; s < problem.scenarios.size(); ++s) {
      Scenario scenario = problem.scenarios[s].scenario;
      scenario.controller.kind = r.kind;
      SimulateOptions options;
      options.record_trace = true;
      std::vector<SimulationResult> sims;
      std::vector<std::string> names;
      options.stop = dir.stop_flag();  // Ctrl-C: the report is abandoned at once
      sims.push_back(simulate(scenario, options));
      dir.check_stop();
      names.push_back("initial gains");
      if (r.found && s < r.best_gains.size()) {
        Scenario tuned = scenario;
        tuned.controller.gains = r.best_gains[s];
        sims.push_back(simulate(tuned, options));
        dir.check_stop();
        names.push_back("tuned gains");
      }
      std::vector<const SimulationResult*> runs;
      std::vector<std::string> shown;
      const std::string stem = r.controller + "-" + stems[s];
      for (std::size_t i = 0; i < sims.size(); ++i) {
        const std::string which = i == 0 ? "initial" : "tuned";
        io::write_file_atomically(root / "traces" / (stem + "-" + which + ".csv"), "trace file",
                                  [&](std::ostream& csv) { write_trace_csv(csv, sims[i]); });
        if (sims[i].trace.empty()) continue;
        runs.push_back(&sims[i]);
        shown.push_back(
            names[i] + (sims[i].ok() ? "" : " (" + std::string(status_name(sims[i].status)) + ")"));
      }
      if (runs.empty()) continue;
      dir.check_stop();
      render_figure(
          error_figure("Formation errors q~ = q_d - q, " + r.controller + " on " +
                           problem.scenarios[s].label + (problem.robust ? " (nominal plant)" : ""),
                       shown, runs, scenario),
          root / "figures" / (stem + "-errors"));
      md << "![Formation errors, " << r.controller << " on " << problem.scenarios[s].label
         << "](figures/" << stem << "-errors.svg)\n\n";
    }
  }
  report.commit();
}

}  // namespace

void write_tuning_report_directory(ReportDirectory& dir, const std::string& source,
                                   const tuning::TuningProblem& problem,
                                   const std::vector<TuningResult>& results,
                                   const std::vector<HistoryPoint>& history,
                                   const std::string& history_path) {
  dir.build({"figures", "traces"}, [&](const std::filesystem::path& root) {
    write_tuning_report_files(dir, root, source, problem, results, history, history_path);
  });
}

}  // namespace formtune
