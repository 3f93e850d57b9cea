// formtune gradient TUNING.yaml [--json] [--check] [--threads N]
//
// The tuning cost and its exact gradient with respect to the tuned values at
// the scenarios' own gains (evaluation 0 of `formtune tune`), per cascade of
// the tuning file, in the gains' natural units; --check adds central finite
// differences at tightened tolerances (docs/tuning.md, "The gradient").
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/command.hpp"
#include "cli/option_checks.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/formats/result_output.hpp"
#include "formtune/tuning/gains/gradient.hpp"
#include "formtune/formats/tuning_yaml.hpp"

namespace formtune::cli {

namespace {

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json named(const std::vector<std::string>& names, const Eigen::VectorXd& v) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < names.size(); ++i)
    j[names[i]] = number_or_null(v(static_cast<Eigen::Index>(i)));
  return j;
}

std::string failure_text(const tuning::GradientReport& r) {
  if (!r.evaluation.ok()) return r.evaluation.message;
  return r.gradient.message;
}

nlohmann::json report_json(const std::vector<tuning::GradientReport>& reports) {
  nlohmann::json out;
  out["results"] = nlohmann::json::array();
  for (const auto& r : reports) {
    nlohmann::json j;
    j["controller"] = r.controller;
    j["cost"] = r.evaluation.ok() ? nlohmann::json(r.evaluation.cost) : nlohmann::json(nullptr);
    j["gradient"] = r.ok() ? named(r.names, r.gradient.gradient) : nlohmann::json(nullptr);
    if (r.checked)
      j["check"] = {{"gradient", named(r.names, r.difference_gradient)},
                    {"relative_difference", named(r.names, r.relative_difference)}};
    if (!r.ok()) j["failure"] = failure_text(r);
    out["results"].push_back(j);
  }
  return out;
}

std::string cell(double v) { return std::isfinite(v) ? format_number(v) : "failed"; }

void report_text(std::ostream& os, const std::string& file,
                 const std::vector<tuning::GradientReport>& reports) {
  os << "formtune gradient " << file
     << ": the cost and its gradient at the scenarios' own gains (natural units)\n";
  for (const auto& r : reports) {
    os << "\n" << r.controller << "  cost ";
    if (!r.ok()) {
      os << (r.evaluation.ok() ? format_number(r.evaluation.cost) : "failed")
         << "\n  failed: " << failure_text(r) << "\n";
      continue;
    }
    os << format_number(r.evaluation.cost) << "\n";
    if (r.names.empty()) {
      os << "  (uses none of the tuned gains)\n";
      continue;
    }
    os << "  " << std::left << std::setw(14) << "value" << std::right << std::setw(14)
       << "gradient";
    if (r.checked) os << std::setw(22) << "finite differences" << std::setw(14) << "rel. diff.";
    os << "\n";
    for (std::size_t i = 0; i < r.names.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      os << "  " << std::left << std::setw(14) << r.names[i] << std::right << std::setw(14)
         << format_number(r.gradient.gradient(k));
      if (r.checked)
        os << std::setw(22) << cell(r.difference_gradient(k)) << std::setw(14)
           << cell(r.relative_difference(k));
      os << "\n";
    }
  }
}

}  // namespace

void add_gradient_command(CLI::App& app, CommandList& commands) {
  struct Options {
    std::string tuning_file;
    bool json = false;
    bool check = false;
    int threads = 0;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("gradient",
                                     "The tuning cost and its exact gradient at the scenarios' own "
                                     "gains, per cascade (sensitivities)");
  sub->add_option("TUNING", opt->tuning_file, "tuning file (YAML, see docs/tuning.md)")->required();
  sub->add_flag("--json", opt->json, "print one JSON object instead of a table");
  sub->add_flag(
      "--check", opt->check,
      "also central finite differences at 1000x tighter tolerances, and the relative difference");
  sub->add_option("--threads", opt->threads, "replace optimizer.threads")
      ->check(whole_number_at_least(1));

  commands.push_back({sub, [opt]() -> int {
                        tuning::TuningProblem problem = load_tuning_file(opt->tuning_file);
                        if (opt->threads > 0) problem.optimizer.threads = opt->threads;
                        if (const std::string why = tuning::gradient_problem(problem); !why.empty())
                          throw InputError(opt->tuning_file + ": the cost has no gradient: " + why);
                        tuning::GradientCheckOptions options;
                        options.check = opt->check;
                        std::vector<tuning::GradientReport> reports;
                        for (const CascadeKind kind : problem.cascades)
                          reports.push_back(tuning::gradient_report(problem, kind, options));
                        if (opt->json)
                          std::cout << report_json(reports).dump(2) << "\n";
                        else
                          report_text(std::cout, opt->tuning_file, reports);
                        std::cout.flush();
                        for (const auto& r : reports)
                          if (!r.ok()) {
                            std::cerr << "formtune: run failed: " << r.controller << ": "
                                      << failure_text(r) << "\n";
                            return 1;
                          }
                        return 0;
                      }});
}

}  // namespace formtune::cli
