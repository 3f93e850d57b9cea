// The history CSV of `formtune tune` (docs/formats.md §7): its rows, its
// fingerprint, and reading it back, for --resume (resume.hpp) and for the
// report's convergence figure.
//
// The second line of a history (after the CSV header, so that CSV readers
// that skip short rows ignore it) is a fingerprint line,
//
//   # formtune tune history v1 fingerprint=<16 hex digits>
//
// a 64-bit FNV-1a hash of everything that decides the optimizer's path: the
// scenarios (label, weight, plant, compensator model, gains, simulation and
// disturbance settings), the cascades, the tuned gains and their bounds, the
// objective, the robust sampling and the optimizer chain and budget (not the
// thread count, which does not change results). A history with another
// fingerprint is foreign; one that does not parse is corrupt: both are
// refused (InputError, exit 2), and so is a row whose cost is not a finite
// number >= 0. A torn last line (the process was killed while writing it) is
// dropped: only the evaluation in flight is lost. How the file is written,
// locked and committed: history.hpp. (Compiled into formtune_tuning_formats.)
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "formtune/formats/history.hpp"
#include "formtune/tuning/gains/resume.hpp"
#include "formtune/tuning/gains/tuner.hpp"
#include "formtune/tuning/gains/tuning_problem.hpp"

namespace formtune::tuning {

/// The second line of every tuning history (without the newline).
std::string history_fingerprint_line(const TuningProblem& problem);

/// The hash of the fingerprint line, as 16 lower-case hex digits.
std::string problem_fingerprint(const TuningProblem& problem);

/// Reads and checks a history against the problem. Throws InputError with a
/// one-line message ("<path>: ...", "<path>:<line>: ...") if the file cannot
/// be read, has no or another fingerprint, or a row does not parse or is out
/// of order.
ResumeHistory load_resume_history(const std::string& path, const TuningProblem& problem);

/// The tune history's header (its value columns are the problem's).
HistoryFormat tuning_history_format(const TuningProblem& problem);

/// One history row of an evaluation (docs/formats.md §7).
std::string tuning_history_row(const TuningProblem& problem, const EvaluationRecord& record);

}  // namespace formtune::tuning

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

/// The rows of a history CSV (tuning_history_row's format), found by the header's
/// column names (controller, evaluation, stage, algorithm, cost, ok; the value
/// columns are those between algorithm and cost). Throws InputError if the
/// file cannot be read or lacks a column.
std::vector<HistoryPoint> read_tuning_history(const std::filesystem::path& csv);

/// The history point of one evaluation (for callers that collect it in memory).
HistoryPoint history_point(const tuning::EvaluationRecord& record);

}  // namespace formtune
