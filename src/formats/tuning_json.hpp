// Writers for tuning results as data: the `tune --json` object (also
// DIR/results.json of `--report`) and the tuned gains as a pasteable YAML
// block; the history rows are tuning_history.hpp's, the human reports
// formtune/reports/tuning_report.hpp. Pure functions; the program decides
// where they go. (Compiled into formtune_tuning_formats.)
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "formtune/models/number_text.hpp"
#include "formtune/tuning/gains/tuner.hpp"

namespace formtune {

/// The `tune --json` object (docs/tuning.md): {"results": [...], "ranking": [...]}, with
/// per-result "stages", "initial_ise", "seconds", "max_evaluations".
nlohmann::json tuning_json(const tuning::TuningProblem& problem,
                           const std::vector<tuning::TuningResult>& results,
                           const std::string& history_path);

/// The tuned gains as YAML lines for a scenario's controller.gains,
/// each indented by `indent` spaces.
std::string gains_yaml_block(const tuning::TuningResult& result, int indent = 4);

}  // namespace formtune
