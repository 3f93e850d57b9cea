// The reports of `formtune tune`: the human report on the terminal (cost and
// ISE tables, NLopt stages, a pasteable YAML gains block, the ranking of
// several cascades), and the report of `formtune tune … --report DIR`: the
// terminal report's tables in Markdown, and figures — the convergence of the
// best cost against the evaluations (per stage), the six formation errors
// against time with the initial and the tuned gains on each scenario
// (re-simulated with a trace), and, with several cascades, the ranking as a
// bar chart. (Compiled into formtune_reports.)
#pragma once

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "formtune/formats/tuning_history.hpp"
#include "formtune/reports/report_directory.hpp"
#include "formtune/tuning/gains/tuner.hpp"

namespace formtune {

/// The spread as text lines (a header line, then one line per parameter),
/// each ending in a newline; `markdown` gives a paragraph and a table instead.
std::string plant_spread_text(const tuning::TuningProblem& problem, bool markdown);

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

/// Writes DIR/report.md (the cost and ISE tables, the gains blocks, the NLopt
/// stages, the ranking), DIR/results.json (tune --json), and under
/// DIR/figures/ (SVG and PNG with their gnuplot scripts and data):
///   convergence        one panel per cascade: evaluated costs, the best cost
///                      per stage, stage starts marked, the initial cost;
///   <cascade>-<scenario>-errors  the six errors, initial and tuned gains;
///   ranking            (several cascades) initial and tuned cost per cascade.
/// The error curves are re-simulated on the scenario's own (nominal) plant;
/// their traces go to DIR/traces/*.csv. `source` is the tuning file's name
/// as the user gave it. DIR is replaced whole or left as it was
/// (report_directory.hpp). Throws RunFailure if gnuplot fails,
/// ReportInterrupted on Ctrl-C (the re-simulations stop at once).
void write_tuning_report_directory(ReportDirectory& dir, const std::string& source,
                                   const tuning::TuningProblem& problem,
                                   const std::vector<tuning::TuningResult>& results,
                                   const std::vector<HistoryPoint>& history,
                                   const std::string& history_path);

}  // namespace formtune
