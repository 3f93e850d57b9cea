// The report of `formtune tune … --report DIR`: the terminal
// report's tables in Markdown, and figures — the convergence of the best cost
// against the evaluations (per stage), the six formation errors against time
// with the initial and the tuned gains on each scenario (re-simulated with a
// trace), and, with several cascades, the ranking as a bar chart.
// (Compiled into formtune_tuning.)
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "formtune/tuning/gains/tuner.hpp"

namespace formtune {

/// One row of the history CSV, as far as the report needs it.
struct HistoryPoint {
  std::string controller;
  int evaluation = 0;     ///< 0-based within the cascade
  int stage = 0;          ///< 0: initial / start; 1…: the chain's stages
  std::string algorithm;  ///< "initial", "start" or the stage's NLopt name
  double cost = 0.0;      ///< the cost, or the penalty when !ok
  bool ok = false;
  bool has_values = false;  ///< the row is a point of the search space
};

/// The rows of a history CSV (HistoryWriter's format), found by the header's
/// column names (controller, evaluation, stage, algorithm, cost, ok; the value
/// columns are those between algorithm and cost). Throws InputError if the
/// file cannot be read or lacks a column.
std::vector<HistoryPoint> read_tuning_history(const std::filesystem::path& csv);

/// The history point of one evaluation (for callers that collect it in memory).
HistoryPoint history_point(const tuning::EvaluationRecord& record);

/// Writes DIR/report.md (the cost and ISE tables, the gains blocks, the NLopt
/// stages, the ranking), DIR/results.json (tune --json), and under
/// DIR/figures/ (SVG and PNG with their gnuplot scripts and data):
///   convergence        one panel per cascade: evaluated costs, the best cost
///                      per stage, stage starts marked, the initial cost;
///   <cascade>-<scenario>-errors  the six errors, initial and tuned gains;
///   ranking            (several cascades) initial and tuned cost per cascade.
/// The error curves are re-simulated on the scenario's own (nominal) plant;
/// their traces go to DIR/traces/*.csv. `source` is the tuning file's name
/// as the user gave it. Throws RunFailure if gnuplot fails.
void write_tuning_report_directory(const std::filesystem::path& dir, const std::string& source,
                                   const tuning::TuningProblem& problem,
                                   const std::vector<tuning::TuningResult>& results,
                                   const std::vector<HistoryPoint>& history,
                                   const std::string& history_path);

}  // namespace formtune
