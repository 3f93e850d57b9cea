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
// refused (InputError, exit 2). A torn last line (the process was killed
// while writing it) is dropped: only the evaluation in flight is lost. As a
// second check, the tuner re-simulates evaluation 0 of each cascade (it also
// needs its integrator step counts for the work limit) and refuses the history
// if its cost differs in any bit from the recorded one.
#pragma once

#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "formtune/simulation/simulator.hpp"
#include "formtune/tuning/gains/tuning_problem.hpp"

namespace formtune::tuning {

/// The second line of every tuning history (without the newline).
std::string history_fingerprint_line(const TuningProblem& problem);

/// The hash of the fingerprint line, as 16 lower-case hex digits.
std::string problem_fingerprint(const TuningProblem& problem);

/// One row of a history.
struct HistoryRow {
  int line = 0;                          ///< 1-based line in the file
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
  std::vector<std::string> columns;              ///< value column names
  std::vector<std::vector<HistoryRow>> cascades; ///< per problem.cascades entry
  int rows = 0;                                  ///< complete rows read
  bool torn_last_line = false;                   ///< a partial last line was dropped

  /// Row `index` of cascade `cascade` if the history has it.
  const HistoryRow* find(int cascade, int index) const;
};

/// Reads and checks a history against the problem. Throws InputError with a
/// one-line message ("<path>: ...", "<path>:<line>: ...") if the file cannot
/// be read, has no or another fingerprint, or a row does not parse or is out
/// of order.
ResumeHistory load_resume_history(const std::string& path, const TuningProblem& problem);

/// The history file of a run. A fresh run writes `path` directly. A resumed
/// run writes `path`.resume.tmp and renames it over `path` (atomically) at
/// the first evaluation that was not in the resumed history, or at commit():
/// killed while replaying, the old history is still whole.
class HistoryFile {
 public:
  /// Throws InputError if the file cannot be written.
  HistoryFile(const std::string& path, bool resuming);
  ~HistoryFile();  ///< removes the temporary file if never committed
  HistoryFile(const HistoryFile&) = delete;
  HistoryFile& operator=(const HistoryFile&) = delete;

  std::ostream& stream() { return out_; }
  /// Writes and flushes the fingerprint line (right after the header).
  void write_fingerprint(const TuningProblem& problem);
  /// Before writing an evaluation: commits once a new one comes.
  void before_row(bool replayed) {
    if (!replayed) commit();
  }
  /// Moves the temporary file into place (once; a no-op for a fresh run).
  void commit();

 private:
  std::string path_;
  std::string write_path_;
  bool pending_ = false;
  std::ofstream out_;
};

}  // namespace formtune::tuning
