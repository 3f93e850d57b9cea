// Resuming a tuning run from its history CSV.
//
// The optimizer is deterministic for a given tuning problem: the same costs
// give the same sequence of gain vectors. A history written by `formtune tune`
// therefore holds the first evaluations of the uninterrupted run; resuming
// replays them from this cache (the tuner asks for evaluation i, the cache
// checks that row i has exactly the same gain-vector bits and returns its
// cost), then simulates from where the job stopped. The final result is the
// uninterrupted run's, bit for bit.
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
// locked and committed: history.hpp. As a second check, the tuner
// re-simulates evaluation 0 of each cascade (it also needs its integrator
// step counts for the work limit) and refuses the history if its cost
// differs in any bit from the recorded one.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "formtune/simulation/simulator.hpp"
#include "formtune/tuning/gains/history.hpp"
#include "formtune/tuning/gains/tuning_problem.hpp"

namespace formtune::tuning {

/// The second line of every tuning history (without the newline).
std::string history_fingerprint_line(const TuningProblem& problem);

/// The hash of the fingerprint line, as 16 lower-case hex digits.
std::string problem_fingerprint(const TuningProblem& problem);

/// One row of a history.
struct HistoryRow {
  int line = 0;  ///< 1-based line in the file
  std::string controller;
  int index = 0;
  int stage = 0;
  std::string algorithm;
  /// Per value column of the problem (value_names over problem.tune): empty
  /// when the row has no value there.
  std::vector<std::optional<double>> columns;
  double cost = 0.0;
  bool ok = false;
  long steps = 0;
  double seconds = 0.0;
  std::optional<SimulationStatus> failure;
  std::string failure_message;
};

/// A parsed history: the rows of each cascade of the problem, in order.
struct ResumeHistory {
  std::string path;
  std::vector<std::string> columns;               ///< value column names
  std::vector<std::vector<HistoryRow>> cascades;  ///< per problem.cascades entry
  int rows = 0;                                   ///< complete rows read
  bool torn_last_line = false;                    ///< a partial last line was dropped

  /// Row `index` of cascade `cascade` if the history has it.
  const HistoryRow* find(int cascade, int index) const;
};

/// Reads and checks a history against the problem. Throws InputError with a
/// one-line message ("<path>: ...", "<path>:<line>: ...") if the file cannot
/// be read, has no or another fingerprint, or a row does not parse or is out
/// of order.
ResumeHistory load_resume_history(const std::string& path, const TuningProblem& problem);

/// The tune history's header (its value columns are the problem's).
HistoryFormat tuning_history_format(const TuningProblem& problem);

struct EvaluationRecord;
/// One history row of an evaluation (docs/formats.md §7).
std::string tuning_history_row(const TuningProblem& problem, const EvaluationRecord& record);

}  // namespace formtune::tuning
