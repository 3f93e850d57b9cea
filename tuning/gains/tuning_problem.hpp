// A gain-tuning problem: which scenarios, which cascades, which gains
// with which bounds, the cost, the optional Monte Carlo over the plant, and
// the optimizer chain. Built by the tuning-file loader (formats/tuning_yaml.hpp) or
// directly in code; every field has an in-class default except the scenarios,
// the cascades and the tuned gains.
//
// The cost of one gain vector g (what the tuner minimizes):
//
//   C(g) = AGG_s ( weight_s * ( sum_j w_j ISE_j(s, g) + effort * E(s, g) ) )
//
// with AGG_s = sum or max over the scenarios, ISE_j the simulated integral of
// q~_j² (docs/model.md §6, j over d1 d2 beta xc yc theta) and E the control effort
// ∫|U_ref|² dt. With `robust`, each scenario's term is the mean (or max) over
// `samples` plants drawn once from `seed` (common random numbers: the same
// plants for every g and every scenario).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "formtune/simulation/scenario.hpp"

namespace formtune::tuning {

/// How a gain is searched: log spreads the search evenly over decades.
enum class Scale { kLog, kLinear };

/// One gain to tune. Bounds hold one value (a shared gain) or one per
/// component (per_component: 6 for the outer gains, 2 for the inner ones).
struct TunedGain {
  std::string name;            ///< one of kGainInfo
  bool per_component = false;  ///< tune each component independently
  Scale scale = Scale::kLog;
  Eigen::VectorXd lower;  ///< > 0, size 1 or the gain's size
  Eigen::VectorXd upper;  ///< > lower
};

struct WeightedScenario {
  std::string label;  ///< as written in the tuning file (preset name or path)
  Scenario scenario;
  double weight = 1.0;  ///< > 0
};

enum class ScenarioAggregate { kSum, kMax };
enum class SampleAggregate { kMean, kMax };

struct Objective {
  Vec6 weights = Vec6::Ones();  ///< w_j on ISE_j, >= 0, in the order of q
  ScenarioAggregate aggregate = ScenarioAggregate::kSum;
  double effort = 0.0;  ///< weight on ∫|U_ref|² dt, >= 0
};

/// A normal distribution of phi (e.g. from `formtune identify`).
struct PhiDistribution {
  Phi mean = Phi::Zero();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  std::string source;  ///< file it came from, for reports
};

/// At most this many plant samples (robust.samples of a tuning file, the
/// samples and points of a sweep): every one is a simulation per evaluation,
/// and the plants are drawn and held up front (README "Limits").
inline constexpr int kMaxPlantSamples = 100000;

/// Monte Carlo over the plant's parameters. Only the plant changes; each
/// scenario's phi_model (the compensator's model) is kept.
struct RobustOptions {
  int samples = 16;  ///< >= 1
  /// Each plant phi_i times an independent factor uniform in [1-s, 1+s]; 0 <= s < 1.
  double phi_spread = 0.1;
  /// Instead of phi_spread: phi ~ Normal(mean, covariance), replacing each
  /// scenario's plant phi (draws with phi1 <= 0 or phi2 <= 0 are redrawn).
  std::optional<PhiDistribution> from;
  /// With `from`: the draws use inflate × covariance (> 0), so a tight fit
  /// can be widened (9: three times the standard deviations).
  double inflate = 1.0;
  SampleAggregate aggregate = SampleAggregate::kMean;
  std::uint64_t seed = 1;
};

/// Derivative-free NLopt algorithms run one after the other, each starting
/// from the best point so far. The defaults were measured on the paper
/// experiments (docs/tuning.md): a global stage that samples the whole box,
/// then a local one that polishes.
struct OptimizerSettings {
  std::vector<std::string> algorithms = {"GN_DIRECT_L", "LN_BOBYQA"};
  /// Over the whole chain, the initial evaluation included; 0 means the
  /// default, which grows with the number n of tuned values.
  int max_evaluations = 0;
  int threads = 0;  ///< 0: all hardware threads
  /// A simulation that needs more than max_steps_ratio × the integrator
  /// steps (at least kMinStepLimit) the starting gains needed is a chattering
  /// loop and counts as an integrator failure ("too much work"); 0: no limit.
  double max_steps_ratio = 10.0;
  static constexpr long kMinStepLimit = 5000;
  /// Multistart: a local stage (LN_*, LD_*) that follows another stage runs
  /// from each of the `multistart` best distinct points evaluated so far
  /// (kMultistartSeparation apart), with the stage's budget shared among
  /// them; 1 (default): from the best point only.
  int multistart = 1;
  static constexpr int kMaxMultistart = 100;
  /// Two starts differ by at least this in some tuned value on the unit box
  /// (a tenth of its interval; of its decades on a log scale).
  static constexpr double kMultistartSeparation = 0.1;
  double xtol_abs = 1e-6;  ///< on the normalized [0, 1] search variables
  double ftol_rel = 1e-9;

  /// The default budget for n tuned values.
  static int default_max_evaluations(int n);
};

struct TuningProblem {
  std::vector<WeightedScenario> scenarios;  ///< at least one
  std::vector<CascadeKind> cascades;        ///< at least one, no repeats
  std::vector<TunedGain> tune;              ///< at least one
  Objective objective;
  std::optional<RobustOptions> robust;
  OptimizerSettings optimizer;
  /// The files read to make it (the tuning file, its scenario files, their
  /// robot and controller files, robust.from); filled by load_tuning_file,
  /// for the program's check that no output overwrites one.
  std::vector<std::string> input_files;

  /// Empty if consistent; else "key.path: what was expected".
  std::string validate() const;
};

/// Whether `name` (with or without "NLOPT_") is a gradient-based local NLopt
/// algorithm (LD_*): the tuner then gives it the exact gradient of the cost
/// (cost.hpp, CostFunction::gradient).
bool is_gradient_algorithm(const std::string& name);

/// Empty if the cost of `problem` has a gradient for every cascade it lists;
/// else why not, naming the key: objective.aggregate or robust.aggregate
/// max (not differentiable where the largest term changes hands), or a
/// scenario whose metrics are not differentiable in the gains
/// (sensitivity_problem of formtune/simulation/sensitivity.hpp: the sign and
/// sat switching functions, continuous-mode anti-windup, a command delay).
std::string gradient_problem(const TuningProblem& problem);

/// The gains of `problem.tune` that `kind` uses, in the problem's order.
std::vector<TunedGain> gains_used_by(const TuningProblem& problem, CascadeKind kind);

/// The size (6 or 2) of a numeric gain, or 0 if `name` is not one.
int gain_size(std::string_view name);

/// Column names of the tuned values: "k1" for a shared gain, "k1_d1" … for
/// an outer gain per component, "kV_u", "kV_w" for an inner one.
std::vector<std::string> value_names(const TunedGain& gain);

}  // namespace formtune::tuning
