// Robustness sweeps (docs/cluster.md): the paper's robustness study
// generalized. Each listed cascade, with given gains, is simulated on one
// scenario over a set of plant perturbations — a grid of the disturbance
// factor k (docs/model.md §5: at the disturbance time every plant phi_i becomes
// k × phi_i) or a Monte Carlo sample of phi (each phi_i times an independent
// uniform factor in [1-s, 1+s], drawn exactly as `tune`'s robust samples with
// the same seed) — and the per-variable ISE of every (cascade, point) is
// returned. The simulations run in parallel on threads, and under mpirun on
// every rank (distributed.hpp: each rank takes every N-th cell to do, rank 0
// gathers them); each is independent and deterministic, so the table is
// identical for any thread count and any number of ranks.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "formtune/simulation/simulator.hpp"

namespace formtune::tuning {

/// One cascade of the sweep, with its gains (the scenario's, then the
/// sweep file's overrides).
struct SweepController {
  std::string label;  ///< the cascade name, "#2"… on repeats
  CascadeKind kind;
  Gains gains;
};

enum class SweepParameter { kDisturbanceFactor, kPhiSample };

/// One plant perturbation.
struct SweepPoint {
  double value = 0.0;     ///< k, or the sample index
  Phi phi = Phi::Zero();  ///< the plant
  std::optional<Disturbance> disturbance;
};

struct SweepProblem {
  std::string scenario_label;
  Scenario scenario;
  std::vector<SweepController> controllers;  ///< at least one
  SweepParameter parameter = SweepParameter::kDisturbanceFactor;
  std::vector<SweepPoint> points;  ///< at least one
  int threads = 0;                 ///< 0: all hardware threads
  /// The files read to make it (the sweep file, its scenario and the files
  /// that reads); filled by load_sweep_file, for the program's check that
  /// no output overwrites one.
  std::vector<std::string> input_files;

  /// "disturbance_factor" or "sample": the CSV column of the points.
  std::string parameter_name() const;
};

/// The grid from, from + h, …, to (n points; n = 1 gives `from`).
std::vector<double> linear_grid(double from, double to, int n);

/// The plants of a phi-spread sample, as draw_plants of cost.hpp draws them.
std::vector<Phi> spread_plants(const Phi& nominal, double spread, int samples, std::uint64_t seed);

struct SweepCell {
  int controller = 0;  ///< index into problem.controllers
  int point = 0;       ///< index into problem.points
  SimulationStatus status = SimulationStatus::kOk;
  std::string message;
  Metrics metrics;
  long steps = 0;
};

/// How a sweep ended (a cell's own failure is in the cell).
enum class SweepStatus {
  kOk,          ///< every cell simulated (some may have failed: SweepResult::failed)
  kInterrupted  ///< the stop flag was raised: the cells not reached are kInterrupted
};
const char* status_name(SweepStatus status);  ///< "ok", "interrupted"

struct SweepResult {
  SweepStatus status = SweepStatus::kOk;
  std::string message;  ///< empty when ok
  /// controller-major: cells[c * points + p].
  std::vector<SweepCell> cells;
  int failed = 0;
  double seconds = 0.0;

  bool ok() const { return status == SweepStatus::kOk; }
};

struct SweepOptions {
  const std::atomic<bool>* stop = nullptr;
  /// Called (under a lock, in completion order) after each simulation.
  std::function<void(const SweepCell&, int done, int total)> on_cell;
  /// Cells already known (a resumed sweep): skipped, their results kept.
  const std::vector<std::optional<SweepCell>>* known = nullptr;
};

SweepResult run_sweep(const SweepProblem& problem, const SweepOptions& options = {});

/// Simulates one cell (its controller and point set) into `cell`.
void simulate_cell(const SweepProblem& problem, SweepCell& cell, const std::atomic<bool>* stop);

}  // namespace formtune::tuning
