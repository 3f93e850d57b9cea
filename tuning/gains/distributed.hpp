// MPI-distributed cost evaluations (docs/cluster.md).
//
// Under `mpirun -n N formtune tune FILE.yaml` every rank reads the same
// tuning file; rank 0 runs the optimizer exactly as a single process does,
// and each cost evaluation's jobs (scenario × plant sample, numbered in the
// reduction order) are spread over the ranks: job j runs on rank j mod N,
// on that rank's threads. Rank 0 sends the gains (and the cascade and step
// limit) to the others with point-to-point messages, runs its own share, and
// gathers every other rank's job results — step counts, status, failure
// time, ISE and effort as raw doubles, messages as text — into the same
// vector the threaded code fills. The reduction then runs on rank 0 in the
// fixed (scenario, sample) order, so the result is bit-identical to the
// non-MPI run for any N and any thread count.
//
// MPI joins only when the process was started by an MPI launcher with more
// than one rank (Open MPI's OMPI_COMM_WORLD_SIZE, or PMI_SIZE /
// SLURM_STEP_NUM_TASKS from Slurm's srun); otherwise — or when built with
// FORMTUNE_WITH_MPI=OFF — the program runs as a single process, as before.
#pragma once

#include <functional>
#include <vector>

#include "formtune/tuning/gains/cost.hpp"
#include "formtune/tuning/gains/sweep.hpp"
#include "formtune/tuning/gains/tuning_problem.hpp"

namespace formtune::tuning {

/// Ranks taking part in evaluations: 1 unless a DistributedSession is active.
int distributed_ranks();
/// This process's rank (0 without a session).
int distributed_rank();

/// Sweeps (sweep.hpp): every rank simulates the cells todo[t] with
/// t mod N == its rank; then the other ranks send theirs to rank 0, which
/// stores them in `cells` and calls `received` for each.
void exchange_sweep_cells(const std::vector<int>& todo, std::vector<SweepCell>& cells,
                          const std::function<void(const SweepCell&)>& received);

/// Rank 0: ask every other rank to run its share of one evaluation.
void send_evaluation(CascadeKind kind, long step_limit, const std::vector<Gains>& gains);
/// Rank 0: the other ranks' job results, placed at their job indices.
void gather_results(const CostFunction& cost, std::vector<JobResult>& results);

/// One MPI session of the program (RAII). On rank 0 the destructor tells
/// the other ranks to stop serving.
class DistributedSession {
 public:
  DistributedSession();
  ~DistributedSession();
  DistributedSession(const DistributedSession&) = delete;
  DistributedSession& operator=(const DistributedSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Whether this build can use MPI (FORMTUNE_WITH_MPI).
  static bool built_with_mpi();

 private:
  int rank_ = 0;
  int size_ = 1;
  bool initialized_ = false;
};

/// Ranks other than 0: run the shares rank 0 asks for, until it stops.
void serve_evaluations(const TuningProblem& problem);

}  // namespace formtune::tuning
