#include "formtune/tuning/gains/sweep.hpp"

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <sstream>

#include "formtune/models/errors.hpp"
#include "formtune/simulation/parallel_for.hpp"
#include "formtune/tuning/gains/history.hpp"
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
  for (const SweepCell& cell : result.cells) {
    if (cell.status == SimulationStatus::kInterrupted)
      result.interrupted = true;
    else if (cell.status != SimulationStatus::kOk)
      ++result.failed;
  }
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

namespace {

std::string cell_row(const SweepCell& c) {
  std::ostringstream row;
  row << c.controller << ',' << c.point << ',' << status_name(c.status);
  for (int j = 0; j < 6; ++j) row << ',' << exact_number(c.metrics.ise(j));
  row << ',' << exact_number(c.metrics.effort) << ',' << c.steps << ','
      << csv_field(c.message, true);
  return row.str();
}

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

}  // namespace

HistoryFormat sweep_history_format() {
  HistoryFormat f;
  f.kind = "sweep";
  f.noun = "sweep";
  f.corrupt_label = "sweep history";
  f.header = "controller,point,status,d1,d2,beta,xc,yc,theta,effort,steps,message";
  return f;
}

std::string sweep_history_row(const SweepCell& cell) { return cell_row(cell); }

std::string sweep_fingerprint(const SweepProblem& p) {
  std::string text;
  auto add = [&](double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%a;", v);
    text += buf;
  };
  auto add_vec = [&](const auto& m) {
    for (Eigen::Index i = 0; i < m.size(); ++i) add(m(i));
  };
  const Scenario& s = p.scenario;
  text += p.scenario_label + ";";
  add(s.robot.a_m);
  add_vec(s.robot.phi_model);
  if (s.robot.saturation) {
    add(s.robot.saturation->u_max);
    add(s.robot.saturation->w_max);
  }
  if (s.controller.anti_windup)
    text += "anti_windup;";  // absent when off: older histories still match
  add(s.simulation.duration_s);
  add(s.simulation.sample_time_s ? *s.simulation.sample_time_s : -1.0);
  add(s.simulation.rtol);
  add(s.simulation.atol);
  for (const auto& c : p.controllers) {
    text += c.label + ";" + cascade_name(c.kind) + ";";
    const Gains& g = c.gains;
    for_each_gain(g, [&](const GainInfo&, const auto& member) { add_vec(member); });
    add(static_cast<double>(static_cast<int>(g.switch_function)));
  }
  text += p.parameter_name() + ";";
  for (const auto& pt : p.points) {
    add(pt.value);
    add_vec(pt.phi);
    if (pt.disturbance) {
      add(pt.disturbance->time_s);
      add_vec(pt.disturbance->factor);
    }
    text += "|";
  }
  return fnv1a_hex(text);
}

SweepHistory load_sweep_history(const std::string& path, const SweepProblem& problem) {
  const HistoryFormat format = sweep_history_format();
  const HistoryText text = read_history(path, format, sweep_fingerprint(problem));
  SweepHistory h;
  h.path = path;
  const int n_points = static_cast<int>(problem.points.size());
  const int n_controllers = static_cast<int>(problem.controllers.size());
  h.cells.resize(static_cast<std::size_t>(n_points) * static_cast<std::size_t>(n_controllers));
  std::vector<std::string> f;
  for (std::size_t i = 0; i < text.rows.size(); ++i) {
    auto corrupt = [&](const std::string& why) { return corrupt_history(text, i, format, why); };
    if (!split_csv_line(text.rows[i], f) || f.size() != 12)
      throw corrupt("expected 12 comma-separated fields");
    SweepCell c;
    if (!parse_integer_field(f[0], c.controller) || !parse_integer_field(f[1], c.point) ||
        c.controller < 0 || c.controller >= n_controllers || c.point < 0 || c.point >= n_points)
      throw corrupt("controller and point must be indices of this sweep");
    bool known = false;
    for (SimulationStatus st : {SimulationStatus::kOk, SimulationStatus::kDegenerateFormation,
                                SimulationStatus::kIntegratorFailure, SimulationStatus::kNonFinite,
                                SimulationStatus::kDiverged})
      if (f[2] == status_name(st)) {
        c.status = st;
        known = true;
      }
    if (!known) throw corrupt("unknown status '" + f[2] + "'");
    const bool ok = c.status == SimulationStatus::kOk;
    for (int j = 0; j < 6; ++j) {
      const std::string& v = f[static_cast<std::size_t>(3 + j)];
      // A finished run has finite ISE >= 0 (a failed one keeps what it had).
      if (!parse_number_field(v, c.metrics.ise(j)) ||
          (ok && !(std::isfinite(c.metrics.ise(j)) && c.metrics.ise(j) >= 0.0)))
        throw corrupt("ISE '" + v + "' is not " + (ok ? "a finite number >= 0" : "a number"));
    }
    if (!parse_number_field(f[9], c.metrics.effort) ||
        (ok && !(std::isfinite(c.metrics.effort) && c.metrics.effort >= 0.0)) ||
        !parse_integer_field(f[10], c.steps) || c.steps < 0)
      throw corrupt("effort and steps must be numbers >= 0");
    c.message = f[11];
    if (ok != c.message.empty()) throw corrupt("the status and the message disagree");
    auto& slot = h.cells[static_cast<std::size_t>(c.controller * n_points + c.point)];
    if (slot) throw corrupt("the same simulation appears twice");
    slot = c;
    if (h.rows == 0) {
      h.first_cell = c.controller * n_points + c.point;
      h.first_line = text.lines[i];
    }
    ++h.rows;
  }
  return h;
}

void verify_sweep_history(const SweepProblem& problem, const SweepHistory& history) {
  if (history.rows == 0) return;
  const SweepCell& recorded = *history.cells.at(static_cast<std::size_t>(history.first_cell));
  SweepCell again = recorded;
  simulate_cell(problem, again, nullptr);
  bool same = again.status == recorded.status && again.steps == recorded.steps &&
              same_bits(again.metrics.effort, recorded.metrics.effort);
  for (int j = 0; j < 6; ++j)
    same = same && same_bits(again.metrics.ise(j), recorded.metrics.ise(j));
  if (!same)
    throw InputError(
        history.path + ":" + std::to_string(history.first_line) + ": simulation (controller " +
        std::to_string(recorded.controller) + ", point " + std::to_string(recorded.point) +
        ") re-simulates to other numbers than the history's: edited, or not this sweep's history");
}

}  // namespace formtune::tuning
