// The tuning cost of one gain vector (tuning_problem.hpp), evaluated as the
// scenarios × plant samples simulations, in parallel, reduced in a fixed
// order so that the result does not depend on the number of threads.
//
// Failed simulations (docs/model.md §5: integrator failure, degenerate formation, a
// non-finite value — or a finite simulation whose cost is not finite) never
// stop the tuning: the whole evaluation gets the penalty
//
//   P = P0 * (1 + (1/J) * sum over the failed simulations f of (1 - t_f / T_f))
//
// where J is the number of simulations per evaluation, t_f the time the run
// stopped and T_f its duration, so a gain vector that fails later costs less
// and the optimizer is pointed back toward the stable region. P0 is set by the
// tuner: 1000 × max(the cost of the starting gains, 1e-12), or 1e6 if the
// starting gains fail too. A penalized evaluation is never reported as best.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "formtune/simulation/simulator.hpp"
#include "formtune/tuning/gains/gain_space.hpp"
#include "formtune/tuning/gains/tuning_problem.hpp"

namespace formtune::tuning {

/// Failure reasons as counted in reports: the SimulationStatus names.
inline constexpr std::array<SimulationStatus, 4> kFailureReasons = {
    SimulationStatus::kDegenerateFormation, SimulationStatus::kIntegratorFailure,
    SimulationStatus::kNonFinite, SimulationStatus::kDiverged};

/// One scenario's share of an evaluation.
struct ScenarioCost {
  /// sum_j w_j ISE_j + effort * E, aggregated over the plant samples
  /// (mean or max), before the scenario weight.
  double cost = 0.0;
  /// ISE per component and effort: the nominal plant's, or with `robust` the
  /// mean over the samples.
  Vec6 ise = Vec6::Zero();
  double effort = 0.0;
};

struct Evaluation {
  /// kOk: every simulation succeeded with a finite cost; kInterrupted: the
  /// stop flag was raised (the value means nothing); else the kind of the
  /// first failing simulation in (scenario, sample) order.
  SimulationStatus status = SimulationStatus::kOk;
  /// Empty when ok; else "<scenario> [sample k]: <simulator's message>".
  std::string message;
  double cost = 0.0;  ///< C(g), or the penalty P when !ok()
  int failed_simulations = 0;
  std::vector<ScenarioCost> scenarios;  ///< empty when !ok
  long steps = 0;                       ///< integrator steps, summed over the simulations
  long max_job_steps = 0;               ///< the most steps one simulation took
  double seconds = 0.0;                 ///< wall time of the evaluation
  double job_seconds = 0.0;             ///< wall time summed over the simulations

  bool ok() const { return status == SimulationStatus::kOk; }
};

/// Plants of the robust samples: plants[s][k] is the phi of sample k of
/// scenario s. Deterministic from the seed on every platform: uniforms are
/// (engine() >> 11) * 2^-53 from std::mt19937_64(seed), normals by Box–Muller
/// (two uniforms each, the cosine branch). With phi_spread, sample k uses
/// uniforms 6k … 6k+5 and the same factors for every scenario; with `from`,
/// the draws are mean + V sqrt(Λ) z (eigen-decomposition of the covariance),
/// redrawn while phi1 <= 0 or phi2 <= 0. Without `robust`: one sample, each
/// scenario's own phi.
std::vector<std::vector<Phi>> draw_plants(const TuningProblem& problem);

/// What one simulation of an evaluation returns (the reduction's input).
struct JobResult {
  long steps = 0;
  double seconds = 0.0;
  SimulationStatus status = SimulationStatus::kOk;
  std::string message;
  double failure_time_s = 0.0;
  double duration_s = 1.0;
  Metrics metrics;
};

/// The gradient of the cost of one gain vector (CostFunction::gradient).
struct GradientEvaluation {
  /// kOk: every sensitivity run succeeded with a finite gradient;
  /// kInterrupted: the stop flag was raised; else the first failure's kind.
  SimulationStatus status = SimulationStatus::kOk;
  std::string message;  ///< empty when ok; else "<scenario> [sample k]: <message>"
  /// dC/dv per tuned value, in the values' natural units (the gains' own),
  /// in the GainSpace's order. For a shared value whose components differ
  /// (evaluation 0 of a shared gain with unequal components) the derivative
  /// of moving every component by the same amount.
  Eigen::VectorXd gradient;
  long steps = 0;        ///< integrator steps, summed over the runs
  double seconds = 0.0;  ///< wall time

  bool ok() const { return status == SimulationStatus::kOk; }
};

class CostFunction {
 public:
  /// Throws InputError if a `from` distribution keeps giving phi1 or phi2 <= 0.
  CostFunction(const TuningProblem& problem, CascadeKind kind);

  /// The cost with the tuned values applied to every scenario (each keeps its
  /// other gains).
  Evaluation evaluate(const GainSpace& space, const Eigen::VectorXd& values,
                      const std::atomic<bool>* stop = nullptr) const;
  /// The cost with each scenario's own gains.
  Evaluation evaluate_scenario_gains(const std::atomic<bool>* stop = nullptr) const;
  /// The cost with explicit gains per scenario.
  Evaluation evaluate_gains(const std::vector<Gains>& gains,
                            const std::atomic<bool>* stop = nullptr) const;

  /// The exact gradient of the cost at the tuned values (each scenario keeps
  /// its other gains): the scenarios × samples sensitivity runs
  /// (formtune/simulation/sensitivity.hpp) on this process's threads, reduced
  /// in (scenario, sample) order exactly as evaluate() reduces the cost, so
  /// the result does not depend on the thread count. Throws InputError if
  /// gradient_problem(problem) is not empty.
  GradientEvaluation gradient(const GainSpace& space, const Eigen::VectorXd& values,
                              const std::atomic<bool>* stop = nullptr) const;
  /// The same with explicit gains per scenario (e.g. each scenario's own).
  GradientEvaluation gradient_at(const GainSpace& space, const std::vector<Gains>& gains,
                                 const std::atomic<bool>* stop = nullptr) const;
  /// The scenarios with their own gains and this cascade.
  std::vector<Gains> scenario_gains() const;
  /// Each scenario's own gains with the tuned values of `values` applied.
  std::vector<Gains> gains_at(const GainSpace& space, const Eigen::VectorXd& values) const;

  void set_penalty_base(double p0) { penalty_base_ = p0; }
  /// Integrator steps above which a simulation counts as an integrator
  /// failure ("too much work": a chattering loop); 0 = no limit.
  void set_step_limit(long steps) { step_limit_ = steps; }
  long step_limit() const { return step_limit_; }
  double penalty_base() const { return penalty_base_; }
  int simulations_per_evaluation() const { return static_cast<int>(jobs_.size()); }
  const std::vector<std::vector<Phi>>& plants() const { return plants_; }
  CascadeKind kind() const { return kind_; }

  /// Building blocks of the distributed evaluation (distributed.hpp): the
  /// jobs (scenario × sample, in reduction order) a rank runs — j with
  /// j mod size == rank — and running some jobs on this process's threads.
  std::vector<int> jobs_of_rank(int rank, int size) const;
  void run_jobs(const std::vector<Gains>& gains, const std::vector<int>& jobs,
                const std::atomic<bool>* stop, std::vector<JobResult>& results) const;

 private:
  struct Job {
    int scenario = 0;
    int sample = 0;
  };
  const TuningProblem& problem_;
  CascadeKind kind_;
  std::vector<Scenario> scenarios_;  ///< with the cascade set
  std::vector<std::vector<Phi>> plants_;
  std::vector<Job> jobs_;
  int threads_ = 1;
  double penalty_base_ = 1e6;
  long step_limit_ = 0;
};

}  // namespace formtune::tuning

namespace formtune {

/// How spread the robust plants are: per parameter the nominal value (the
/// `from` file's phi, or the first scenario's), and the least and the
/// greatest value drawn over the samples (of the first scenario: with
/// phi_spread every scenario gets the same factors).
struct PlantSpread {
  int samples = 0;
  Phi nominal = Phi::Zero();
  Phi min = Phi::Zero();
  Phi max = Phi::Zero();
};
/// Empty without `robust`.
std::optional<PlantSpread> plant_spread(const tuning::TuningProblem& problem);

}  // namespace formtune
