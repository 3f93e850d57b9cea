// Writers for tuning results: the `tune --json` object, the human
// report (cost and ISE tables, NLopt stages, a pasteable YAML gains block, the
// ranking of several cascades); the history rows are resume.hpp's. Pure
// functions on streams; the program decides where they go. (Compiled into formtune_tuning.)
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "formtune/tuning/gains/tuner.hpp"

namespace formtune {

/// Shortest decimal text that reads back as exactly `value` (for gains a
/// user pastes into a scenario: the re-simulated cost is then the reported one).
std::string round_trip_number(double value);

/// {"results": [...], "ranking": [...]} as the issue specifies, plus
/// per-result "stages", "initial_ise", "seconds", "max_evaluations".
nlohmann::json tuning_json(const tuning::TuningProblem& problem,
                           const std::vector<tuning::TuningResult>& results,
                           const std::string& history_path);

/// The tuned gains as YAML lines for a scenario's controller.gains,
/// each indented by `indent` spaces.
std::string gains_yaml_block(const tuning::TuningResult& result, int indent = 4);

/// One cascade's report; then, with several cascades, the ranking table.
void write_tuning_report(std::ostream& out, const std::string& source,
                         const tuning::TuningProblem& problem,
                         const std::vector<tuning::TuningResult>& results,
                         const std::string& history_path);

}  // namespace formtune
