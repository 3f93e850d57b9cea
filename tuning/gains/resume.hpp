// Resuming a tuning run from its history CSV.
//
// The optimizer is deterministic for a given tuning problem: the same costs
// give the same sequence of gain vectors. A history written by `formtune tune`
// therefore holds the first evaluations of the uninterrupted run; resuming
// replays them from this cache (the tuner asks for evaluation i, the cache
// checks that row i has exactly the same gain-vector bits and returns its
// cost), then simulates from where the job stopped. The final result is the
// uninterrupted run's, bit for bit. As a second check, the tuner re-simulates
// evaluation 0 of each cascade (it also needs its integrator step counts for
// the work limit) and refuses the history if its cost differs in any bit from
// the recorded one.
//
// The history's format, its fingerprint and its reader (load_resume_history):
// formtune/formats/tuning_history.hpp.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "formtune/simulation/simulator.hpp"

namespace formtune::tuning {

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

}  // namespace formtune::tuning
