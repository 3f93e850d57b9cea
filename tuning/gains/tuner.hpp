// The tuner: minimizes the cost of cost.hpp over the GainSpace of each
// cascade with a chain of derivative-free NLopt algorithms, and returns a
// summary (like ceres::Solver::Summary) per cascade.
//
// Evaluation 0 is the scenarios' own gains (the "initial" cost). If the
// search space cannot represent them exactly (a shared gain whose components
// differ, or a value outside the bounds), evaluation 1 is the starting point
// the search space makes of them (values_of). Each stage of the chain starts
// from the best point so far (a local stage with optimizer.multistart = K
// from each of the K best distinct points so far, one after the other). The reported point is the
// best evaluated one (never an extrapolation), so its cost re-simulates exactly.
#pragma once

#include <array>
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "formtune/tuning/gains/cost.hpp"
#include "formtune/tuning/gains/gain_space.hpp"
#include "formtune/tuning/gains/resume.hpp"
#include "formtune/tuning/gains/tuning_problem.hpp"

namespace formtune::tuning {

/// One NLopt stage of the chain.
struct StageReport {
  std::string algorithm;  ///< NLopt name, e.g. "LN_BOBYQA"
  int stage = 0;          ///< 1-based place in the chain
  /// 0: the stage ran once; k >= 1: its k-th start (optimizer.multistart),
  /// from the k-th best distinct point evaluated before the stage.
  int start = 0;
  std::string status;      ///< NLopt result, lower case ("xtol_reached", "maxeval_reached", …)
                           ///< or "interrupted"
  int evaluations = 0;     ///< simulations of gain vectors in this stage
  double best_cost = 0.0;  ///< best cost after the stage
};

/// The starts of a multistart stage: of the points (on the unit box) with
/// these costs, the indices of the `count` best, best first (ties: the lower
/// index, i.e. the earlier evaluation), each at least `separation` from
/// every start before it in some coordinate (max norm); fewer if fewer are
/// that distinct. The first is always the best point.
std::vector<std::size_t> multistart_starts(const std::vector<Eigen::VectorXd>& unit_points,
                                           const std::vector<double>& costs, int count,
                                           double separation);

/// How reports name a stage: "2", or "2.3" for the third start of a
/// multistart stage 2.
std::string stage_label(const StageReport& stage);

/// What the history file and the progress line see after every evaluation.
struct EvaluationRecord {
  std::string controller;
  int cascade_index = 0;  ///< 0-based position in problem.cascades
  int index = 0;          ///< 0-based within the cascade
  int stage = 0;          ///< 0: initial / start point; 1…: the chain's stages
  std::string algorithm;  ///< "initial", "start" or the stage's NLopt name
  const std::vector<SearchVariable>* variables = nullptr;
  Eigen::VectorXd values;  ///< the tuned values (empty if not representable)
  const Evaluation* evaluation = nullptr;
  double best_cost = 0.0;   ///< best successful cost so far (NaN if none)
  int max_evaluations = 0;  ///< the cascade's budget
  double elapsed_s = 0.0;   ///< since the cascade started
  /// The evaluation was already in the history being resumed (its cost
  /// comes from there, or was re-simulated and checked against it).
  bool replayed = false;
};

/// A tuned value that ended on, or near, a face of its box: the optimum may
/// lie outside the bounds (docs/tuning.md, "Gains on the bounds").
struct BoundContact {
  std::string column;  ///< the value's name as in the history header: "k1", "kV_u", "k1_xc"
  bool upper = false;  ///< near the upper bound (else the lower one)
  double value = 0.0;  ///< the tuned value
  double bound = 0.0;  ///< the bound it is near
};

/// "Near" a bound: within this distance of a face of the unit box [0, 1]
/// that every tuned value is mapped to (gain_space.hpp), i.e. within 0.1 %
/// of the interval on its scale (of the decades on a log scale).
inline constexpr double kNearBoundUnit = 1e-3;

/// The values of `values` within kNearBoundUnit of a face of the unit box, in
/// the space's order.
std::vector<BoundContact> bound_contacts(const GainSpace& space, const Eigen::VectorXd& values);

struct TuneOptions {
  /// Raised (e.g. by a SIGINT handler): the running simulations and NLopt
  /// stop at once and the best point so far is reported, marked interrupted.
  const std::atomic<bool>* stop = nullptr;
  std::function<void(const EvaluationRecord&)> on_evaluation;
  /// Resume (resume.hpp): evaluations found here are replayed instead of
  /// simulated; the tuner throws InputError if the history does not match
  /// the run (another problem, or a corrupted cost).
  const ResumeHistory* resume = nullptr;
};

/// How a cascade's tuning ended.
enum class TuningStatus {
  kOk,            ///< some point succeeded: best_values is the tuned point
  kInterrupted,   ///< the stop flag was raised: the best point so far (if found)
  kFailed,        ///< no evaluated point succeeded
  kNothingToTune  ///< the cascade uses none of the tuned gains
};
/// "ok", "interrupted", "failed", "nothing to tune" (the JSON's and the reports' words).
const char* status_name(TuningStatus status);

struct TuningResult {
  TuningStatus status = TuningStatus::kOk;
  std::string message;  ///< empty when ok; else what happened ("stopped after 12 evaluations")
  CascadeKind kind;
  std::string controller;
  std::vector<TunedGain> gains;  ///< tuned gains this cascade uses
  std::vector<SearchVariable> variables;
  Evaluation initial;                  ///< the scenarios' own gains
  bool found = false;                  ///< some point of the space succeeded
  Eigen::VectorXd best_values;         ///< the tuned values (if found)
  Evaluation best;                     ///< their evaluation (if found)
  std::vector<Gains> best_gains;       ///< per scenario, the tuned values applied
  std::vector<BoundContact> at_bound;  ///< tuned values on or near a bound (if found)
  int evaluations = 0;                 ///< gain vectors simulated, initial included
  /// Gradients computed for a gradient algorithm (LD_*): each one is the
  /// scenarios × samples sensitivity runs at an evaluated point.
  int gradient_evaluations = 0;
  int failed_gradients = 0;      ///< of which a sensitivity run failed
  int replayed_evaluations = 0;  ///< of which taken from a resumed history
  int max_evaluations = 0;
  std::array<int, kFailureReasons.size()> failures{};  ///< failed evaluations by reason
  std::vector<StageReport> stages;
  double seconds = 0.0;
  double penalty_base = 0.0;  ///< P0 of cost.hpp
  long step_limit = 0;        ///< integrator steps per simulation (0: none)

  int failed_evaluations() const;
  bool ok() const { return status == TuningStatus::kOk; }
  /// The tuned cost, or the initial one when nothing was found.
  double final_cost() const;
};

/// Throws InputError if an algorithm name is not a derivative-free or LD_*
/// NLopt algorithm, or an LD_* one is asked for a cost without a gradient
/// (gradient_problem; the loader checks first, with file and key).
TuningResult tune_cascade(const TuningProblem& problem, CascadeKind kind, int cascade_index,
                          const TuneOptions& options = {});

/// Every cascade of the problem, in order; stops after an interruption.
std::vector<TuningResult> tune(const TuningProblem& problem, const TuneOptions& options = {});

/// Controller names by tuned cost, best first (ties keep the problem's
/// order); cascades where nothing succeeded come last.
std::vector<std::string> ranking(const std::vector<TuningResult>& results);

/// Whether `name` is an NLopt algorithm the tuner runs: derivative-free
/// (e.g. "LN_BOBYQA") or local gradient-based ("LD_SLSQP", given the exact
/// gradient); the "NLOPT_" prefix is optional. Empty if so, else why not.
std::string check_algorithm(const std::string& name);

}  // namespace formtune::tuning
