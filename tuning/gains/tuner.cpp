#include "formtune/tuning/gains/tuner.hpp"

#include <nlopt.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <type_traits>

#include "formtune/models/errors.hpp"
#include "formtune/simulation/detail/c_boundary.hpp"

namespace formtune::tuning {

namespace {

using Clock = std::chrono::steady_clock;

std::string strip_prefix(const std::string& name) {
  return name.rfind("NLOPT_", 0) == 0 ? name.substr(6) : name;
}

std::string lower_case(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

/// Gradient-based algorithms that run a local optimizer inside: they get LD_LBFGS.
bool needs_gradient_local_optimizer(nlopt_algorithm a) {
  return a == NLOPT_LD_AUGLAG || a == NLOPT_LD_AUGLAG_EQ;
}

/// Algorithms that run a local optimizer inside: they get LN_BOBYQA.
bool needs_local_optimizer(nlopt_algorithm a) {
  return a == NLOPT_GN_MLSL || a == NLOPT_GN_MLSL_LDS || a == NLOPT_G_MLSL ||
         a == NLOPT_G_MLSL_LDS || a == NLOPT_AUGLAG || a == NLOPT_AUGLAG_EQ ||
         a == NLOPT_LN_AUGLAG || a == NLOPT_LN_AUGLAG_EQ;
}

/// A local algorithm (LN_*, LD_*): one that a multistart runs from several points.
bool is_local(const std::string& name) {
  const std::string bare = strip_prefix(name);
  return bare.rfind("LN_", 0) == 0 || bare.rfind("LD_", 0) == 0;
}

/// An NLopt optimizer, destroyed with it however run_stage leaves.
struct NloptDestroy {
  void operator()(nlopt_opt o) const noexcept { nlopt_destroy(o); }
};
using NloptHandle = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, NloptDestroy>;

class Search {
 public:
  Search(const TuningProblem& problem, CascadeKind kind, int cascade_index,
         const TuneOptions& options, TuningResult& result)
      : problem_(problem),
        options_(options),
        result_(result),
        space_(result.gains),
        cost_(problem, kind),
        cascade_index_(cascade_index),
        start_(Clock::now()) {}

  void run() {
    const int n = space_.dimension();
    result_.max_evaluations = problem_.optimizer.max_evaluations > 0
                                  ? problem_.optimizer.max_evaluations
                                  : OptimizerSettings::default_max_evaluations(n);
    // Evaluation 0: the scenarios' own gains.
    const Gains& first = problem_.scenarios.front().scenario.controller.gains;
    bool representable = true;
    for (const auto& ws : problem_.scenarios) {
      const Gains& g = ws.scenario.controller.gains;
      representable =
          representable && space_.represents(g) && space_.values_of(g) == space_.values_of(first);
    }
    const Eigen::VectorXd v0 = space_.values_of(first);
    cost_.set_penalty_base(1e6);
    if (!evaluate_initial(representable ? v0 : Eigen::VectorXd(), "initial")) return finish();
    if (n == 0) return finish();
    if (!representable) {
      if (!evaluate_point(v0, "start", 0)) return finish();
      // The penalty scale follows the starting point of the search.
      if (result_.found) cost_.set_penalty_base(1000.0 * std::max(result_.best.cost, 1e-12));
    }

    const auto& chain = problem_.optimizer.algorithms;
    for (std::size_t s = 0; s < chain.size() && !interrupted_; ++s) {
      const int remaining = result_.max_evaluations - result_.evaluations;
      const int stages_left = static_cast<int>(chain.size() - s);
      const int budget = s + 1 == chain.size() ? remaining : remaining / stages_left;
      const int stage_index = static_cast<int>(s) + 1;
      const int multistart = problem_.optimizer.multistart;
      if (multistart <= 1 || s == 0 || !is_local(chain[s])) {
        result_.stages.push_back(run_stage(chain[s], stage_index, budget, nullptr));
        continue;
      }
      // Multistart: the starts are fixed before the stage runs (the points
      // the earlier stages evaluated), so they do not depend on the order
      // the starts run in; each start gets an equal share of what is left.
      const std::vector<Start> starts = distinct_best_points(multistart);
      const int stage_end = result_.evaluations + budget;
      for (std::size_t k = 0; k < starts.size() && !interrupted_; ++k) {
        const int left = stage_end - result_.evaluations;
        const int share = left / static_cast<int>(starts.size() - k);
        StageReport report = run_stage(chain[s], stage_index, share, &starts[k]);
        report.start = static_cast<int>(k) + 1;
        result_.stages.push_back(report);
      }
    }
    finish();
  }

 private:
  /// Evaluates the scenarios' own gains; false if interrupted.
  bool evaluate_initial(const Eigen::VectorXd& values, const char* label) {
    Evaluation e = cost_.evaluate_scenario_gains(options_.stop);
    if (e.status == SimulationStatus::kInterrupted) {
      // Reports read `initial`: it must say that it never completed.
      result_.initial = e;
      interrupted_ = true;
      return false;
    }
    if (e.ok()) {
      cost_.set_penalty_base(1000.0 * std::max(e.cost, 1e-12));
      // Work limits: a simulation needing max_steps_ratio × the integrator
      // steps of the starting gains is a chattering loop: a failure.
      const double ratio = problem_.optimizer.max_steps_ratio;
      if (ratio > 0.0) {
        const long limit =
            std::max(OptimizerSettings::kMinStepLimit,
                     static_cast<long>(ratio * static_cast<double>(e.max_job_steps)));
        cost_.set_step_limit(limit);
      }
    }
    result_.step_limit = cost_.step_limit();
    result_.initial = e;
    result_.penalty_base = cost_.penalty_base();
    bool replayed = false;
    if (const HistoryRow* row = replay_row()) {
      // Re-simulated (the work limit needs its step counts): it must be the
      // history's evaluation 0 to the bit.
      check_values(*row, values);
      if (std::bit_cast<std::uint64_t>(row->cost) != std::bit_cast<std::uint64_t>(e.cost))
        throw InputError(history_where(*row) + ": evaluation 0 of " + result_.controller +
                         " re-simulates to cost " + std::to_string(e.cost) + ", the history says " +
                         std::to_string(row->cost) + ": not this problem's history");
      replayed = true;
    }
    if (values.size() > 0) consider(values, e);
    record(values, e, 0, label, replayed);
    return true;
  }

  /// Evaluates one point; false if interrupted.
  bool evaluate_point(const Eigen::VectorXd& values, const char* label, int stage) {
    Evaluation e;
    const bool replayed = replay(values, e);
    if (!replayed) e = cost_.evaluate(space_, values, options_.stop);
    if (e.status == SimulationStatus::kInterrupted) {
      interrupted_ = true;
      return false;
    }
    consider(values, e);
    record(values, e, stage, label, replayed);
    return true;
  }

  /// The history row of the next evaluation, if resuming and it has one.
  const HistoryRow* replay_row() const {
    return options_.resume ? options_.resume->find(cascade_index_, result_.evaluations) : nullptr;
  }

  std::string history_where(const HistoryRow& row) const {
    return options_.resume->path + ":" + std::to_string(row.line);
  }

  /// Throws unless the row holds exactly these values (bit for bit).
  void check_values(const HistoryRow& row, const Eigen::VectorXd& values) const {
    const auto& columns = options_.resume->columns;
    std::vector<std::optional<double>> expected(columns.size());
    if (values.size() > 0)
      for (std::size_t i = 0; i < space_.variables().size(); ++i) {
        const auto it = std::find(columns.begin(), columns.end(), space_.variables()[i].column);
        if (it != columns.end())
          expected[static_cast<std::size_t>(it - columns.begin())] =
              values(static_cast<Eigen::Index>(i));
      }
    bool same = row.controller == result_.controller && row.columns.size() == expected.size();
    for (std::size_t k = 0; same && k < expected.size(); ++k)
      same = expected[k].has_value() == row.columns[k].has_value() &&
             (!expected[k] || std::bit_cast<std::uint64_t>(*expected[k]) ==
                                  std::bit_cast<std::uint64_t>(*row.columns[k]));
    if (!same)
      throw InputError(
          history_where(row) + ": evaluation " + std::to_string(row.index) + " of " +
          result_.controller +
          " holds other gains than the optimizer asks for: not this problem's history");
  }

  /// Fills `e` from the history if it has the next evaluation.
  bool replay(const Eigen::VectorXd& values, Evaluation& e) const {
    const HistoryRow* row = replay_row();
    if (!row) return false;
    check_values(*row, values);
    e = Evaluation{};
    // The reader guarantees a failure reason on every failed row.
    e.status = row->ok ? SimulationStatus::kOk : *row->failure;
    e.message = row->failure_message;
    e.cost = row->cost;
    e.failed_simulations = row->ok ? 0 : 1;
    e.steps = row->steps;
    e.seconds = row->seconds;
    return true;
  }

  /// A point a multistart stage may start from: an evaluated, successful one.
  struct Start {
    Eigen::VectorXd values;  ///< the tuned values
    Eigen::VectorXd unit;    ///< the same point on the unit box
    double cost = 0.0;
  };

  /// The starts of a multistart stage (multistart_starts) among the
  /// successful points evaluated so far.
  std::vector<Start> distinct_best_points(int count) const {
    std::vector<Eigen::VectorXd> units;
    std::vector<double> costs;
    for (const Start& s : evaluated_) {
      units.push_back(s.unit);
      costs.push_back(s.cost);
    }
    std::vector<Start> starts;
    for (const std::size_t i :
         multistart_starts(units, costs, count, OptimizerSettings::kMultistartSeparation))
      starts.push_back(evaluated_[i]);
    return starts;
  }

  void consider(const Eigen::VectorXd& values, const Evaluation& e) {
    // Bounded by the evaluation budget (max_evaluations), like the history.
    if (e.ok() && problem_.optimizer.multistart > 1 && values.size() == space_.dimension())
      evaluated_.push_back({values, space_.unit_of_values(values), e.cost});
    if (e.ok() && (!result_.found || e.cost < result_.best.cost)) {
      result_.found = true;
      result_.best = e;
      result_.best_values = values;
      best_unit_ = space_.unit_of_values(values);
    }
  }

  void record(const Eigen::VectorXd& values, const Evaluation& e, int stage,
              const std::string& algorithm, bool replayed) {
    ++result_.evaluations;
    if (replayed) ++result_.replayed_evaluations;
    for (std::size_t r = 0; r < kFailureReasons.size(); ++r)
      if (!e.ok() && kFailureReasons[r] == e.status) ++result_.failures[r];
    if (!options_.on_evaluation) return;
    EvaluationRecord rec;
    rec.controller = result_.controller;
    rec.cascade_index = cascade_index_;
    rec.index = result_.evaluations - 1;
    rec.stage = stage;
    rec.algorithm = algorithm;
    rec.variables = &space_.variables();
    rec.values = values;
    rec.evaluation = &e;
    rec.best_cost = result_.found ? result_.best.cost : std::numeric_limits<double>::quiet_NaN();
    rec.max_evaluations = result_.max_evaluations;
    rec.elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
    rec.replayed = replayed;
    options_.on_evaluation(rec);
  }

  struct StageContext {
    Search* search;
    nlopt_opt opt;
    int stage;
    std::string algorithm;
    int evaluations = 0;
    /// A multistart start other than the best point (else null): NLopt's
    /// first evaluation there reuses its known cost, as for the best point.
    const Start* start = nullptr;
    Eigen::VectorXd start_gradient;  ///< dC/dv at the start, once computed
    /// What the objective threw (a resumed history that does not match, an
    /// on_evaluation callback's error), rethrown once nlopt_optimize returns.
    detail::CallbackGuard guard;
  };

  /// NLopt's objective: NLopt is C, so an exception stops the optimizer
  /// (nlopt_force_stop) and waits in the stage's guard instead of unwinding
  /// through it. After one, every call returns at once: nothing is
  /// evaluated or recorded after the error, as when it propagated.
  static double objective(unsigned n, const double* x, double* grad, void* data) {
    auto& c = *static_cast<StageContext*>(data);
    const double cost = c.guard.failed()
                            ? HUGE_VAL
                            : c.guard.guarded([&] { return evaluate(n, x, grad, c); }, HUGE_VAL);
    if (c.guard.failed()) nlopt_force_stop(c.opt);
    return cost;
  }

  static double evaluate(unsigned n, const double* x, double* grad, StageContext& c) {
    Search& s = *c.search;
    if (s.options_.stop && s.options_.stop->load()) {
      s.interrupted_ = true;
      nlopt_force_stop(c.opt);
      return HUGE_VAL;
    }
    // NLopt's local methods evaluate their start point, the best so far: reuse it.
    if (s.result_.found && std::equal(x, x + n, s.best_unit_.data())) {
      if (grad && !s.unit_gradient(s.result_.best_values, s.best_gradient_, grad, c))
        return HUGE_VAL;
      return s.result_.best.cost;
    }
    // The same for a multistart start: an evaluated point, not simulated again.
    if (c.start && std::equal(x, x + n, c.start->unit.data())) {
      if (grad && !s.unit_gradient(c.start->values, c.start_gradient, grad, c)) return HUGE_VAL;
      return c.start->cost;
    }
    const Eigen::VectorXd values = s.space_.values_of_unit(x);
    Evaluation e;
    const bool replayed = s.replay(values, e);
    if (!replayed) e = s.cost_.evaluate(s.space_, values, s.options_.stop);
    if (e.status == SimulationStatus::kInterrupted) {
      s.interrupted_ = true;
      nlopt_force_stop(c.opt);
      return HUGE_VAL;
    }
    Eigen::VectorXd gradient;
    if (grad) {
      // A gradient algorithm: the exact gradient of this point's cost. A
      // penalized point gets 0 (its cost, 1000x the start's, already sends
      // the line search back).
      if (e.ok()) {
        if (!s.unit_gradient(values, gradient, grad, c)) return HUGE_VAL;
      } else {
        std::fill(grad, grad + n, 0.0);
      }
    }
    ++c.evaluations;
    const bool better = e.ok() && (!s.result_.found || e.cost < s.result_.best.cost);
    s.consider(values, e);
    if (better) s.best_gradient_ = gradient;
    s.record(values, e, c.stage, c.algorithm, replayed);
    return e.cost;
  }

  /// The gradient of the cost at `values` in the unit box (chain rule
  /// through the scaling, gain_space.hpp) into grad; `natural` caches it in
  /// the values' units (computed if empty). False if interrupted.
  bool unit_gradient(const Eigen::VectorXd& values, Eigen::VectorXd& natural, double* grad,
                     StageContext& c) {
    const int n = space_.dimension();
    if (natural.size() != n) {
      const GradientEvaluation g = cost_.gradient(space_, values, options_.stop);
      ++result_.gradient_evaluations;
      if (g.status == SimulationStatus::kInterrupted) {
        interrupted_ = true;
        nlopt_force_stop(c.opt);
        return false;
      }
      natural = g.ok() ? g.gradient : Eigen::VectorXd::Zero(n);
      if (!g.ok()) ++result_.failed_gradients;
    }
    const Eigen::VectorXd d = space_.value_derivatives(values);
    for (int i = 0; i < n; ++i) grad[i] = natural(i) * d(i);
    return true;
  }

  /// Runs one stage of the chain from `from` (null: the best point so far).
  StageReport run_stage(const std::string& name, int stage_index, int budget, const Start* from) {
    StageReport report;
    report.algorithm = strip_prefix(name);
    report.stage = stage_index;
    const nlopt_algorithm algorithm = nlopt_algorithm_from_string(report.algorithm.c_str());
    const unsigned n = static_cast<unsigned>(space_.dimension());
    if (budget <= 0) {
      report.status = "maxeval_reached";
      report.best_cost = result_.found ? result_.best.cost : result_.initial.cost;
      return report;
    }
    const NloptHandle opt(nlopt_create(algorithm, n));
    if (!opt) throw RunFailure("NLopt cannot create the algorithm " + name);
    NloptHandle local;
    const std::vector<double> lower(n, 0.0), upper(n, 1.0);
    // NLopt's setters fail only on invalid arguments or out of memory: say
    // which one, instead of optimizing with a setting silently missing.
    auto set = [&](nlopt_result r, const char* what) {
      if (r < 0)
        throw RunFailure("NLopt " + name + ": " + what + " failed (" + nlopt_result_to_string(r) +
                         ")");
    };
    set(nlopt_set_lower_bounds(opt.get(), lower.data()), "set_lower_bounds");
    set(nlopt_set_upper_bounds(opt.get(), upper.data()), "set_upper_bounds");
    set(nlopt_set_maxeval(opt.get(), budget), "set_maxeval");
    set(nlopt_set_xtol_abs1(opt.get(), problem_.optimizer.xtol_abs), "set_xtol_abs1");
    set(nlopt_set_ftol_rel(opt.get(), problem_.optimizer.ftol_rel), "set_ftol_rel");
    set(nlopt_set_initial_step1(opt.get(), 0.1), "set_initial_step1");
    if (needs_local_optimizer(algorithm) || needs_gradient_local_optimizer(algorithm)) {
      local.reset(nlopt_create(
          needs_gradient_local_optimizer(algorithm) ? NLOPT_LD_LBFGS : NLOPT_LN_BOBYQA, n));
      if (!local) throw RunFailure("NLopt cannot create the local optimizer of " + name);
      set(nlopt_set_xtol_abs1(local.get(), problem_.optimizer.xtol_abs), "local set_xtol_abs1");
      set(nlopt_set_ftol_rel(local.get(), problem_.optimizer.ftol_rel), "local set_ftol_rel");
      set(nlopt_set_local_optimizer(opt.get(), local.get()), "set_local_optimizer");
    }
    // Stochastic algorithms (CRS, ISRES, ESCH, MLSL): reproducible runs.
    nlopt_srand(static_cast<unsigned long>(stage_index));
    StageContext context{this, opt.get(), stage_index, report.algorithm, 0, nullptr, {}, {}};
    if (from && !(result_.found && from->unit == best_unit_)) context.start = from;
    set(nlopt_set_min_objective(opt.get(), &Search::objective, &context), "set_min_objective");

    std::vector<double> x(n);
    const Eigen::VectorXd start = from ? from->unit
                                  : result_.found
                                      ? best_unit_
                                      : space_.unit_of_values(space_.values_of(
                                            problem_.scenarios.front().scenario.controller.gains));
    for (unsigned i = 0; i < n; ++i) x[i] = start(i);
    double f = 0.0;
    const nlopt_result r = nlopt_optimize(opt.get(), x.data(), &f);
    context.guard.rethrow();

    report.evaluations = context.evaluations;
    if (interrupted_)
      report.status = "interrupted";
    else
      report.status = lower_case(nlopt_result_to_string(r) ? nlopt_result_to_string(r) : "unknown");
    report.best_cost = result_.found ? result_.best.cost : std::numeric_limits<double>::quiet_NaN();
    return report;
  }

  void finish() {
    if (options_.resume) {
      const auto& rows = options_.resume->cascades.at(static_cast<std::size_t>(cascade_index_));
      if (!interrupted_ && static_cast<int>(rows.size()) > result_.evaluations)
        throw InputError(history_where(rows[static_cast<std::size_t>(result_.evaluations)]) +
                         ": the history has more evaluations of " + result_.controller +
                         " than the tuning makes: not this problem's history");
      if (result_.found && result_.best.scenarios.empty()) {
        // The best point came from the history, which keeps only its cost:
        // re-simulate it for the per-scenario ISE (deterministic: same bits).
        const Evaluation e = cost_.evaluate(space_, result_.best_values, nullptr);
        if (std::bit_cast<std::uint64_t>(e.cost) != std::bit_cast<std::uint64_t>(result_.best.cost))
          throw InputError(options_.resume->path + ": the best evaluation of " +
                           result_.controller + " re-simulates to cost " + std::to_string(e.cost) +
                           ", the history says " + std::to_string(result_.best.cost) +
                           ": not this problem's history");
        result_.best = e;
      }
    }
    result_.seconds = std::chrono::duration<double>(Clock::now() - start_).count();
    result_.penalty_base = cost_.penalty_base();
    if (result_.found) {
      result_.at_bound = bound_contacts(space_, result_.best_values);
      result_.best_gains.clear();
      for (const auto& ws : problem_.scenarios) {
        Gains g = ws.scenario.controller.gains;
        space_.apply(result_.best_values, g);
        result_.best_gains.push_back(g);
      }
    }
    if (interrupted_) {
      result_.status = TuningStatus::kInterrupted;
      result_.message = "stopped after " + std::to_string(result_.evaluations) + " evaluations" +
                        (result_.found ? "; the best point so far is reported" : "");
    } else if (result_.variables.empty()) {
      result_.status = TuningStatus::kNothingToTune;
      result_.message = result_.controller + " uses none of the tuned gains";
    } else if (!result_.found) {
      result_.status = TuningStatus::kFailed;
      result_.message = "none of the " + std::to_string(result_.evaluations) +
                        " evaluated gain vectors succeeded";
    } else {
      result_.status = TuningStatus::kOk;
      result_.message.clear();
    }
  }

  const TuningProblem& problem_;
  const TuneOptions& options_;
  TuningResult& result_;
  bool interrupted_ = false;  ///< the stop flag was seen: every loop ends
  GainSpace space_;
  CostFunction cost_;
  int cascade_index_;
  Clock::time_point start_;
  Eigen::VectorXd best_unit_;
  Eigen::VectorXd best_gradient_;  ///< dC/dv at the best point, if computed
  std::vector<Start> evaluated_;   ///< successful points, kept for multistart only
};

}  // namespace

std::vector<BoundContact> bound_contacts(const GainSpace& space, const Eigen::VectorXd& values) {
  std::vector<BoundContact> contacts;
  if (values.size() != space.dimension()) return contacts;
  const Eigen::VectorXd unit = space.unit_of_values(values);
  for (int i = 0; i < space.dimension(); ++i) {
    const SearchVariable& v = space.variables()[static_cast<std::size_t>(i)];
    const bool low = unit(i) <= kNearBoundUnit, high = unit(i) >= 1.0 - kNearBoundUnit;
    if (low || high) contacts.push_back({v.column, high, values(i), high ? v.upper : v.lower});
  }
  return contacts;
}

std::vector<std::size_t> multistart_starts(const std::vector<Eigen::VectorXd>& unit_points,
                                           const std::vector<double>& costs, int count,
                                           double separation) {
  std::vector<std::size_t> order(costs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return costs[a] < costs[b]; });
  std::vector<std::size_t> starts;
  for (const std::size_t i : order) {
    if (static_cast<int>(starts.size()) >= count) break;
    bool distinct = true;
    for (const std::size_t j : starts)
      distinct = distinct && (unit_points[i] - unit_points[j]).cwiseAbs().maxCoeff() >= separation;
    if (distinct) starts.push_back(i);
  }
  return starts;
}

std::string stage_label(const StageReport& stage) {
  return std::to_string(stage.stage) + (stage.start > 0 ? "." + std::to_string(stage.start) : "");
}

int TuningResult::failed_evaluations() const {
  return std::accumulate(failures.begin(), failures.end(), 0);
}

const char* status_name(TuningStatus status) {
  switch (status) {
    case TuningStatus::kOk: return "ok";
    case TuningStatus::kInterrupted: return "interrupted";
    case TuningStatus::kFailed: return "failed";
    case TuningStatus::kNothingToTune: return "nothing to tune";
  }
  return "?";
}

double TuningResult::final_cost() const { return found ? best.cost : initial.cost; }

std::string check_algorithm(const std::string& name) {
  const std::string bare = strip_prefix(name);
  const nlopt_algorithm a = nlopt_algorithm_from_string(bare.c_str());
  if (static_cast<int>(a) < 0 || a >= NLOPT_NUM_ALGORITHMS) return "not an NLopt algorithm";
  const char* canonical = nlopt_algorithm_to_string(a);
  if (!canonical || bare != canonical) return "not an NLopt algorithm";
  // LD_* get the exact gradient (CostFunction::gradient). The global
  // gradient-based ones (GD_*) and the MLSL variants are not offered: a
  // GN_ stage followed by an LD_ one does their job.
  if (bare.rfind("LD_", 0) == 0) return {};
  if (bare.size() > 1 && bare[1] == 'D')
    return "a global gradient-based algorithm (use a GN_ one, then an LD_ one such as LD_SLSQP)";
  return {};
}

TuningResult tune_cascade(const TuningProblem& problem, CascadeKind kind, int cascade_index,
                          const TuneOptions& options) {
  for (const std::string& a : problem.optimizer.algorithms)
    if (const std::string why = check_algorithm(a); !why.empty())
      throw InputError("optimizer.algorithms: " + a + ": " + why);
  for (const std::string& a : problem.optimizer.algorithms)
    if (is_gradient_algorithm(a))
      if (const std::string why = gradient_problem(problem); !why.empty())
        throw InputError("optimizer.algorithm: " + a +
                         " needs the gradient of the cost, which is not defined here: " + why);
  TuningResult result;
  result.kind = kind;
  result.controller = cascade_name(kind);
  result.gains = gains_used_by(problem, kind);
  Search search(problem, kind, cascade_index, options, result);
  result.variables = GainSpace(result.gains).variables();
  search.run();
  return result;
}

std::vector<TuningResult> tune(const TuningProblem& problem, const TuneOptions& options) {
  std::vector<TuningResult> results;
  for (std::size_t i = 0; i < problem.cascades.size(); ++i) {
    results.push_back(tune_cascade(problem, problem.cascades[i], static_cast<int>(i), options));
    if (results.back().status == TuningStatus::kInterrupted) break;
  }
  return results;
}

std::vector<std::string> ranking(const std::vector<TuningResult>& results) {
  std::vector<std::size_t> order(results.size());
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](std::size_t i) {
    const TuningResult& r = results[i];
    const bool usable = r.found || r.initial.ok();
    return std::make_pair(usable ? 0 : 1, usable ? r.final_cost() : 0.0);
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  std::vector<std::string> names;
  for (std::size_t i : order) names.push_back(results[i].controller);
  return names;
}

}  // namespace formtune::tuning
