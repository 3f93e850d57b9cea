#include "formtune/tuning/gains/sweep.hpp"

#include <chrono>
#include <cmath>
#include <mutex>

#include "formtune/models/errors.hpp"
#include "formtune/simulation/detail/parallel_for.hpp"
#include "formtune/tuning/gains/cost.hpp"
#include "formtune/tuning/gains/distributed.hpp"

namespace formtune::tuning {

std::string SweepProblem::parameter_name() const {
  return parameter == SweepParameter::kDisturbanceFactor ? "disturbance_factor" : "sample";
}

std::vector<double> linear_grid(double from, double to, int n) {
  std::vector<double> v;
  if (n <= 1) return {from};
  for (int i = 0; i < n; ++i)
    v.push_back(i + 1 == n ? to : from + (to - from) * static_cast<double>(i) / (n - 1));
  return v;
}

std::vector<Phi> spread_plants(const Phi& nominal, double spread, int samples, std::uint64_t seed) {
  TuningProblem p;
  WeightedScenario ws;
  ws.scenario.robot.phi = nominal;
  p.scenarios.push_back(ws);
  RobustOptions r;
  r.samples = samples;
  r.phi_spread = spread;
  r.seed = seed;
  p.robust = r;
  return draw_plants(p).front();
}

void simulate_cell(const SweepProblem& problem, SweepCell& cell, const std::atomic<bool>* stop) {
  const SweepController& c = problem.controllers[static_cast<std::size_t>(cell.controller)];
  const SweepPoint& p = problem.points[static_cast<std::size_t>(cell.point)];
  Scenario sc = problem.scenario;
  sc.controller.kind = c.kind;
  sc.controller.gains = c.gains;
  sc.robot.phi = p.phi;
  sc.disturbance = p.disturbance;
  SimulateOptions so;
  so.stop = stop;
  const SimulationResult r = simulate(sc, so);
  cell.status = r.status;
  cell.message = r.message;
  cell.metrics = r.metrics;
  cell.steps = r.steps;
}

SweepResult run_sweep(const SweepProblem& problem, const SweepOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const int n_points = static_cast<int>(problem.points.size());
  const int n_cells = static_cast<int>(problem.controllers.size()) * n_points;
  SweepResult result;
  result.cells.resize(static_cast<std::size_t>(n_cells));
  std::vector<int> todo;
  for (int i = 0; i < n_cells; ++i) {
    SweepCell& cell = result.cells[static_cast<std::size_t>(i)];
    cell.controller = i / n_points;
    cell.point = i % n_points;
    if (options.known && static_cast<int>(options.known->size()) > i && (*options.known)[i])
      cell = *(*options.known)[i];
    else
      todo.push_back(i);
  }
  int done = n_cells - static_cast<int>(todo.size());
  // Under MPI each rank simulates every N-th cell to do (distributed.hpp).
  const int ranks = distributed_ranks();
  const std::vector<int> all_todo = todo;
  if (ranks > 1) {
    todo.clear();
    for (std::size_t t = 0; t < all_todo.size(); ++t)
      if (static_cast<int>(t % static_cast<std::size_t>(ranks)) == distributed_rank())
        todo.push_back(all_todo[t]);
  }
  std::mutex mutex;
  parallel_for(static_cast<int>(todo.size()), problem.threads, [&](int t) {
    SweepCell& cell = result.cells[static_cast<std::size_t>(todo[t])];
    simulate_cell(problem, cell, options.stop);
    if (cell.status == SimulationStatus::kInterrupted) return;
    std::lock_guard<std::mutex> lock(mutex);
    ++done;
    if (options.on_cell) options.on_cell(cell, done, n_cells);
  });
  if (ranks > 1)
    exchange_sweep_cells(all_todo, result.cells, [&](const SweepCell& cell) {
      ++done;
      if (options.on_cell) options.on_cell(cell, done, n_cells);
    });
  int stopped = 0;
  for (const SweepCell& cell : result.cells) {
    if (cell.status == SimulationStatus::kInterrupted)
      ++stopped;
    else if (cell.status != SimulationStatus::kOk)
      ++result.failed;
  }
  if (stopped > 0) {
    result.status = SweepStatus::kInterrupted;
    result.message = "stopped with " + std::to_string(stopped) + " of " +
                     std::to_string(result.cells.size()) + " cells not simulated";
  }
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

const char* status_name(SweepStatus status) {
  return status == SweepStatus::kInterrupted ? "interrupted" : "ok";
}

}  // namespace formtune::tuning
