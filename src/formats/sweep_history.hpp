// The sweep history of `formtune sweep` (docs/formats.md §7, docs/cluster.md):
// its rows and fingerprint, and reading it back for --resume. How the file is
// written, locked and committed: history.hpp. (Compiled into
// formtune_tuning_formats.)
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "formtune/formats/history.hpp"
#include "formtune/tuning/gains/sweep.hpp"

namespace formtune::tuning {

/// 16 hex digits of a 64-bit FNV-1a hash of the sweep (scenario settings,
/// controllers and gains, every point's plant and disturbance), as in
/// tuning_history.hpp; the thread count is left out.
std::string sweep_fingerprint(const SweepProblem& problem);

/// The sweep history (history.hpp): header
/// `controller,point,status,d1,d2,beta,xc,yc,theta,effort,steps,message`,
/// the fingerprint line, then one row per finished simulation in completion
/// order (indices into the problem, numbers exact, the message quoted).
HistoryFormat sweep_history_format();
std::string sweep_history_row(const SweepCell& cell);

/// A sweep history read back for --resume: the finished cells.
struct SweepHistory {
  std::string path;
  std::vector<std::optional<SweepCell>> cells;  ///< controller-major, as SweepResult
  int rows = 0;
  int first_cell = -1;  ///< the cell of the first row (verify_sweep_history)
  int first_line = 0;
};

/// Throws InputError (one line: file[:line]: what) if the file is unreadable,
/// belongs to another sweep (fingerprint) or is corrupt — including an ok row
/// whose ISE or effort is not a finite number >= 0, or whose message is not
/// empty; a torn last line is dropped.
SweepHistory load_sweep_history(const std::string& path, const SweepProblem& problem);

/// Re-simulates the history's first row and throws InputError unless its
/// status, steps, ISE and effort are the recorded ones to the bit (as
/// `tune --resume` re-simulates evaluation 0).
void verify_sweep_history(const SweepProblem& problem, const SweepHistory& history);

}  // namespace formtune::tuning
