#include "formtune/tuning/gains/cost.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <thread>

#include "formtune/models/errors.hpp"
#include "formtune/simulation/detail/parallel_for.hpp"
#include "formtune/simulation/sensitivity.hpp"
#include "formtune/tuning/gains/distributed.hpp"

namespace formtune::tuning {

namespace {

/// A uniform in [0, 1) from the raw 64-bit engine output (portable, unlike
/// std::uniform_real_distribution).
double uniform(std::mt19937_64& engine) { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }

/// A standard normal by Box–Muller from two uniforms (the cosine branch).
double standard_normal(std::mt19937_64& engine) {
  const double u1 = uniform(engine);
  const double u2 = uniform(engine);
  return std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

}  // namespace

std::vector<std::vector<Phi>> draw_plants(const TuningProblem& problem) {
  const std::size_t n_scenarios = problem.scenarios.size();
  std::vector<std::vector<Phi>> plants(n_scenarios);
  if (!problem.robust) {
    for (std::size_t s = 0; s < n_scenarios; ++s)
      plants[s].push_back(problem.scenarios[s].scenario.robot.phi);
    return plants;
  }
  const RobustOptions& r = *problem.robust;
  std::mt19937_64 engine(r.seed);
  std::vector<Phi> draws;
  if (r.from) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(
        0.5 * (r.from->covariance + r.from->covariance.transpose()));
    // inflate scales the covariance, so sqrt(inflate) the deviations.
    const Eigen::Matrix<double, 6, 6> root =
        eig.eigenvectors() * (r.inflate * eig.eigenvalues().cwiseMax(0.0)).cwiseSqrt().asDiagonal();
    for (int k = 0; k < r.samples; ++k) {
      Phi phi;
      int tries = 0;
      do {
        if (++tries > 1000)
          throw InputError(r.from->source +
                           ": the covariance is so wide that 1000 draws in a row had phi1 <= 0 "
                           "or phi2 <= 0");
        Phi z;
        for (int i = 0; i < 6; ++i) z(i) = standard_normal(engine);
        phi = r.from->mean + root * z;
      } while (!(phi(0) > 0.0 && phi(1) > 0.0));
      draws.push_back(phi);
    }
    for (std::size_t s = 0; s < n_scenarios; ++s) plants[s] = draws;
  } else {
    std::vector<Phi> factors;
    for (int k = 0; k < r.samples; ++k) {
      Phi f;
      for (int i = 0; i < 6; ++i) f(i) = 1.0 + r.phi_spread * (2.0 * uniform(engine) - 1.0);
      factors.push_back(f);
    }
    for (std::size_t s = 0; s < n_scenarios; ++s)
      for (const Phi& f : factors)
        plants[s].push_back(problem.scenarios[s].scenario.robot.phi.cwiseProduct(f));
  }
  return plants;
}

CostFunction::CostFunction(const TuningProblem& problem, CascadeKind kind)
    : problem_(problem),
      kind_(kind),
      plants_(draw_plants(problem)),
      threads_(resolve_threads(problem.optimizer.threads)) {
  for (std::size_t s = 0; s < problem.scenarios.size(); ++s) {
    Scenario sc = problem.scenarios[s].scenario;
    sc.controller.kind = kind;
    scenarios_.push_back(sc);
    for (std::size_t k = 0; k < plants_[s].size(); ++k)
      jobs_.push_back({static_cast<int>(s), static_cast<int>(k)});
  }
}

Evaluation CostFunction::evaluate(const GainSpace& space, const Eigen::VectorXd& values,
                                  const std::atomic<bool>* stop) const {
  return evaluate_gains(gains_at(space, values), stop);
}

std::vector<Gains> CostFunction::gains_at(const GainSpace& space,
                                          const Eigen::VectorXd& values) const {
  std::vector<Gains> gains;
  for (const Scenario& sc : scenarios_) {
    Gains g = sc.controller.gains;
    space.apply(values, g);
    gains.push_back(g);
  }
  return gains;
}

std::vector<Gains> CostFunction::scenario_gains() const {
  std::vector<Gains> gains;
  for (const Scenario& sc : scenarios_) gains.push_back(sc.controller.gains);
  return gains;
}

GradientEvaluation CostFunction::gradient(const GainSpace& space, const Eigen::VectorXd& values,
                                          const std::atomic<bool>* stop) const {
  return gradient_at(space, gains_at(space, values), stop);
}

GradientEvaluation CostFunction::gradient_at(const GainSpace& space,
                                             const std::vector<Gains>& gains,
                                             const std::atomic<bool>* stop) const {
  if (const std::string why = gradient_problem(problem_); !why.empty())
    throw InputError("the cost has no gradient: " + why);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  std::vector<GainParameter> parameters;
  for (const SearchVariable& v : space.variables()) parameters.push_back({v.gain, v.component});
  const int n_jobs = static_cast<int>(jobs_.size());
  const int P = space.dimension();
  // d(cost of the job) / d v, and the job's run; fixed slots, filled in any order.
  std::vector<Eigen::VectorXd> d_cost(n_jobs, Eigen::VectorXd::Zero(P));
  std::vector<SimulationResult> runs(n_jobs);
  parallel_for(n_jobs, threads_, [&](int j) {
    const Job& job = jobs_[j];
    Scenario sc = scenarios_[job.scenario];
    sc.controller.gains = gains[job.scenario];
    sc.robot.phi = plants_[job.scenario][job.sample];
    SimulateOptions options;
    options.stop = stop;
    // The sensitivities' error control takes more steps than the plain
    // run: the work limit of the cost (a chattering loop) with room for that.
    if (step_limit_ > 0) options.max_steps = 4 * step_limit_ + 1;
    const MetricSensitivities m = simulate_sensitivities(sc, parameters, options);
    runs[j] = m.run;
    if (m.run.ok())
      d_cost[j] =
          m.ise.transpose() * problem_.objective.weights + problem_.objective.effort * m.effort;
  });
  // The reduction of evaluate_gains (mean over the samples, weighted sum
  // over the scenarios), in (scenario, sample) order.
  GradientEvaluation g;
  g.gradient = Eigen::VectorXd::Zero(P);
  bool interrupted = false;
  for (int j = 0; j < n_jobs; ++j) {
    g.steps += runs[j].steps;
    if (runs[j].status == SimulationStatus::kInterrupted) interrupted = true;
    if (!runs[j].ok() && g.ok()) {
      g.status = runs[j].status;
      const Job& job = jobs_[j];
      g.message = problem_.scenarios[job.scenario].label;
      if (problem_.robust) g.message += " sample " + std::to_string(job.sample);
      g.message += ": " + runs[j].message;
    }
  }
  // A stop request wins over a failure seen before it: the caller stops.
  if (interrupted) g.status = SimulationStatus::kInterrupted;
  if (g.ok()) {
    int j = 0;
    for (std::size_t s = 0; s < scenarios_.size(); ++s) {
      const int n_samples = static_cast<int>(plants_[s].size());
      Eigen::VectorXd sum = Eigen::VectorXd::Zero(P);
      for (int k = 0; k < n_samples; ++k, ++j) sum += d_cost[j];
      g.gradient += problem_.scenarios[s].weight * (sum / n_samples);
    }
    if (!g.gradient.allFinite()) {
      g.status = SimulationStatus::kNonFinite;
      g.message = "the gradient is not finite";
    }
  }
  if (!g.ok()) g.gradient.setZero();
  g.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return g;
}

Evaluation CostFunction::evaluate_scenario_gains(const std::atomic<bool>* stop) const {
  std::vector<Gains> gains;
  for (const Scenario& sc : scenarios_) gains.push_back(sc.controller.gains);
  return evaluate_gains(gains, stop);
}

std::vector<int> CostFunction::jobs_of_rank(int rank, int size) const {
  std::vector<int> mine;
  for (int j = 0; j < static_cast<int>(jobs_.size()); ++j)
    if (j % size == rank) mine.push_back(j);
  return mine;
}

void CostFunction::run_jobs(const std::vector<Gains>& gains, const std::vector<int>& mine,
                            const std::atomic<bool>* stop, std::vector<JobResult>& results) const {
  using Clock = std::chrono::steady_clock;
  // The simulator bounds the work itself (max_steps: deterministic) and sees
  // the caller's stop flag at every right-hand side.
  parallel_for(static_cast<int>(mine.size()), threads_, [&](int i) {
    const int j = mine[static_cast<std::size_t>(i)];
    const Job& job = jobs_[j];
    Scenario sc = scenarios_[job.scenario];
    sc.controller.gains = gains[job.scenario];
    sc.robot.phi = plants_[job.scenario][job.sample];
    SimulateOptions options;
    options.stop = stop;
    if (step_limit_ > 0) options.max_steps = step_limit_ + 1;
    const auto start = Clock::now();
    const SimulationResult r = simulate(sc, options);
    JobResult& out = results[j];
    out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    out.steps = r.steps;
    out.status = r.status;
    out.message = r.message;
    out.failure_time_s = r.failure_time_s;
    out.duration_s = sc.simulation.duration_s;
    out.metrics = r.metrics;
  });
}

Evaluation CostFunction::evaluate_gains(const std::vector<Gains>& gains,
                                        const std::atomic<bool>* stop) const {
  using Clock = std::chrono::steady_clock;
  const int n_jobs = static_cast<int>(jobs_.size());
  const auto t0 = Clock::now();
  std::vector<JobResult> results(n_jobs);
  // Under MPI (distributed.hpp) rank 0 sends the gains to the other ranks,
  // simulates its own share of the jobs and gathers theirs: every job's result
  // ends up here, and the reduction below is the same whoever ran it.
  const int ranks = distributed_ranks();
  if (ranks > 1) send_evaluation(kind_, step_limit_, gains);
  run_jobs(gains, jobs_of_rank(0, ranks), stop, results);
  if (ranks > 1) gather_results(*this, results);

  // The reduction, in (scenario, sample) order whatever the thread count.
  Evaluation e;
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double lost = 0.0;
  bool interrupted = false;
  for (int j = 0; j < n_jobs; ++j) {
    JobResult& r = results[j];
    e.steps += r.steps;
    e.max_job_steps = std::max(e.max_job_steps, r.steps);
    e.job_seconds += r.seconds;
    if (r.status == SimulationStatus::kOk && step_limit_ > 0 && r.steps > step_limit_) {
      r.status = SimulationStatus::kIntegratorFailure;
      r.message = "too much work: " + std::to_string(r.steps) +
                  " integrator steps, more than the limit " + std::to_string(step_limit_) +
                  " (a chattering loop)";
      r.failure_time_s = r.duration_s;
    }
    if (r.status == SimulationStatus::kInterrupted) {
      interrupted = true;
      continue;
    }
    if (r.status == SimulationStatus::kOk) {
      const double c = problem_.objective.weights.dot(r.metrics.ise) +
                       problem_.objective.effort * r.metrics.effort;
      if (std::isfinite(c)) continue;
      r.status = SimulationStatus::kNonFinite;
      r.message = "the cost is not finite";
      r.failure_time_s = r.duration_s;
    }
    ++e.failed_simulations;
    lost += std::clamp(1.0 - r.failure_time_s / r.duration_s, 0.0, 1.0);
    if (e.ok()) {
      e.status = r.status;
      const Job& job = jobs_[j];
      e.message = problem_.scenarios[job.scenario].label;
      if (problem_.robust) e.message += " sample " + std::to_string(job.sample);
      e.message += ": " + r.message;
    }
  }
  if (interrupted) {
    // A stop request wins over a failure seen before it: the value means nothing.
    e.status = SimulationStatus::kInterrupted;
    e.cost = std::numeric_limits<double>::quiet_NaN();
    return e;
  }
  if (e.failed_simulations > 0) {
    e.cost = penalty_base_ * (1.0 + lost / n_jobs);
    return e;
  }

  const bool max_over_samples =
      problem_.robust && problem_.robust->aggregate == SampleAggregate::kMax;
  const bool max_over_scenarios = problem_.objective.aggregate == ScenarioAggregate::kMax;
  double total = 0.0;
  int j = 0;
  for (std::size_t s = 0; s < scenarios_.size(); ++s) {
    ScenarioCost sc;
    const int n_samples = static_cast<int>(plants_[s].size());
    for (int k = 0; k < n_samples; ++k, ++j) {
      const Metrics& m = results[j].metrics;
      const double c = problem_.objective.weights.dot(m.ise) + problem_.objective.effort * m.effort;
      sc.cost = max_over_samples ? (k == 0 ? c : std::max(sc.cost, c)) : sc.cost + c;
      sc.ise += m.ise;
      sc.effort += m.effort;
    }
    if (!max_over_samples) sc.cost /= n_samples;
    sc.ise /= n_samples;
    sc.effort /= n_samples;
    const double weighted = problem_.scenarios[s].weight * sc.cost;
    total = max_over_scenarios ? (s == 0 ? weighted : std::max(total, weighted)) : total + weighted;
    e.scenarios.push_back(sc);
  }
  e.cost = total;
  if (!std::isfinite(total)) {
    e.status = SimulationStatus::kNonFinite;
    e.message = "the total cost is not finite";
    e.failed_simulations = n_jobs;
    e.cost = penalty_base_ * 2.0;
    e.scenarios.clear();
  }
  return e;
}

}  // namespace formtune::tuning

namespace formtune {

std::optional<PlantSpread> plant_spread(const tuning::TuningProblem& problem) {
  if (!problem.robust || problem.scenarios.empty()) return std::nullopt;
  const std::vector<Phi> plants = tuning::draw_plants(problem).front();
  PlantSpread spread;
  spread.samples = static_cast<int>(plants.size());
  spread.nominal = problem.robust->from ? problem.robust->from->mean
                                        : problem.scenarios.front().scenario.robot.phi;
  spread.min = spread.max = plants.front();
  for (const Phi& phi : plants) {
    spread.min = spread.min.cwiseMin(phi);
    spread.max = spread.max.cwiseMax(phi);
  }
  return spread;
}

}  // namespace formtune
