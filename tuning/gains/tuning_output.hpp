// Writers for tuning results: the `tune --json` object, the human
// report (cost and ISE tables, NLopt stages, a pasteable YAML gains block, the
// ranking of several cascades); the history rows are resume.hpp's. Pure
// functions on streams; the program decides where they go. (Compiled into formtune_tuning.)
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "formtune/tuning/gains/tuner.hpp"

namespace formtune {

/// Shortest decimal text that reads back as exactly `value` (for gains a
/// user pastes into a scenario: the re-simulated cost is then the reported one).
std::string round_trip_number(double value);

/// How spread the robust plants are: per parameter the nominal value (the
/// `from` file's phi, or the first scenario's), and the least and the
/// greatest value drawn over the samples (of the first scenario: with
/// phi_spread every scenario gets the same factors).
struct PlantSpread {
  int samples = 0;
  Phi nominal = Phi::Zero();
  Phi min = Phi::Zero();
  Phi max = Phi::Zero();
};
/// Empty without `robust`.
std::optional<PlantSpread> plant_spread(const tuning::TuningProblem& problem);
/// The spread as text lines (a header line, then one line per parameter),
/// each ending in a newline; `markdown` gives a paragraph and a table instead.
std::string plant_spread_text(const tuning::TuningProblem& problem, bool markdown);

/// {"results": [...], "ranking": [...]} as the issue specifies, plus
/// per-result "stages", "initial_ise", "seconds", "max_evaluations".
nlohmann::json tuning_json(const tuning::TuningProblem& problem,
                           const std::vector<tuning::TuningResult>& results,
                           const std::string& history_path);

/// The tuned gains as YAML lines for a scenario's controller.gains,
/// each indented by `indent` spaces.
std::string gains_yaml_block(const tuning::TuningResult& result, int indent = 4);

/// The tuned values on or near a bound, e.g. "kV_u = 9.988 (upper 10), k1 = 0.1
/// (lower 0.1)"; empty if none.
std::string bound_contacts_text(const tuning::TuningResult& result);
/// The hint that goes with it: which bounds to widen ("the optimum may lie
/// outside the box: widen tune.kV.upper and tune again").
std::string bound_contacts_hint(const tuning::TuningResult& result);

/// One cascade's report; then, with several cascades, the ranking table.
void write_tuning_report(std::ostream& out, const std::string& source,
                         const tuning::TuningProblem& problem,
                         const std::vector<tuning::TuningResult>& results,
                         const std::string& history_path);

}  // namespace formtune
