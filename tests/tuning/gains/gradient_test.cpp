// The exact gradient of the tuning cost (CostFunction::gradient,
// gradient_report) against central finite differences for all six
// cascades, over several scenarios (continuous with a disturbance, sampled
// with a disturbance and a binding saturation) and robust plant samples; its
// independence of the thread count; and gradient chains (LD_*) on problems
// whose optimum is known.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "formtune/models/errors.hpp"
#include "formtune/tuning/gains/cost.hpp"
#include "formtune/tuning/gains/gain_space.hpp"
#include "formtune/tuning/gains/gradient.hpp"
#include "formtune/tuning/gains/tuner.hpp"
#include "formtune/formats/tuning_yaml.hpp"
#include "fixtures/test_scenarios.hpp"

namespace formtune::tuning {
namespace {

using formtune::testing::analytic_ise_xc;
using formtune::testing::analytic_scenario_yaml;
using formtune::testing::short_paper_yaml;
using formtune::testing::test_dir;
using formtune::testing::write_file;

TuningProblem load(const std::string& name, const std::string& tuning_yaml,
                   const std::vector<std::pair<std::string, std::string>>& scenarios) {
  const auto dir = test_dir(name);
  for (const auto& [file, text] : scenarios) write_file(dir / file, text);
  write_file(dir / "tuning.yaml", tuning_yaml);
  return load_tuning_file((dir / "tuning.yaml").string());
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// paper-exp1 for 6 s with a disturbance (x1.5 at 3 s); sampled (Ts = 0.05,
/// the disturbance between two samples) it also saturates, binding at the
/// start. switch_width 0.5 keeps the sampled *-smcv loops from chattering
/// (docs/model.md §5.6): a chattering discrete loop has no smooth cost.
std::string scenario(bool sampled) {
  std::string s = short_paper_yaml(6.0, "pd", sampled ? 0.05 : 0.0);
  s = replaced(s, "controller: {name: pd}", "controller: {name: pd, gains: {switch_width: 0.5}}");
  if (sampled)
    s = replaced(s, "-0.0004, 0.9865]}", "-0.0004, 0.9865], saturation: {u_max: 1.5, w_max: 3}}");
  s += sampled ? "disturbance: {time: 3.025, factor: 1.5}\n"
               : "disturbance: {time: 3, factor: 1.5}\n";
  return s;
}

const char* kAllCascades =
    "scenarios: [c.yaml, {scenario: s.yaml, weight: 0.5}]\n"
    "controller: all\n"
    "tune:\n"
    "  k1: {lower: 0.1, upper: 20}\n"
    "  lambda_pF: {lower: 0.1, upper: 10, per_component: true}\n"
    "  delta_c: {lower: 0.05, upper: 5, scale: linear}\n"
    "  QD: {lower: 0.5, upper: 50, per_component: true}\n"
    "  kV: {lower: 0.05, upper: 10, per_component: true}\n"
    "  switch_width: {lower: 0.05, upper: 2}\n"
    "objective: {weights: {d1: 1, d2: 1, beta: 1, xc: 1, yc: 1, theta: 2}, effort: 0.01}\n"
    "robust: {samples: 2, phi_spread: 0.1, seed: 3}\n"
    "optimizer: {threads: THREADS}\n";

TuningProblem all_cascades(const std::string& threads) {
  return load("gradient_all_" + threads, replaced(kAllCascades, "THREADS", threads),
              {{"c.yaml", scenario(false)}, {"s.yaml", scenario(true)}});
}

TEST(TuningGradient, MatchesCentralDifferencesForAllSixCascades) {
  const TuningProblem problem = all_cascades("2");
  ASSERT_EQ(problem.cascades.size(), 6u);
  GradientCheckOptions options;
  options.check = true;
  for (const CascadeKind kind : problem.cascades) {
    const GradientReport r = gradient_report(problem, kind, options);
    ASSERT_TRUE(r.ok()) << r.controller << ": " << r.evaluation.message << r.gradient.message;
    ASSERT_TRUE(r.checked);
    ASSERT_FALSE(r.names.empty());
    // Relative 1e-4 per entry (the reasoning of
    // tests/simulation/sensitivity_test.cpp: differences at 10^4x tighter
    // tolerances and a 1e-4 relative step are good to ~1e-7 of the largest
    // entry; at 1000x, lambda_pF_beta of smc-smcv, 1 % of the largest, was
    // off by 2.7e-4 in the differences, not in the gradient, which moves by
    // < 1e-6 when its own tolerances are tightened), against the larger of the entry
    // and 1e-3 of the largest entry, so that an entry close to 0 (a gain
    // that barely matters) is held to the gradient's scale.
    const double largest = r.difference_gradient.cwiseAbs().maxCoeff();
    for (std::size_t i = 0; i < r.names.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      const double fd = r.difference_gradient(k);
      EXPECT_NEAR(r.gradient.gradient(k), fd, 1e-4 * std::max(std::abs(fd), 1e-3 * largest))
          << r.controller << " " << r.names[i];
    }
  }
}

TEST(TuningGradient, IsTheSameForAnyThreadCount) {
  std::vector<Eigen::VectorXd> gradients;
  for (const char* threads : {"1", "3"}) {
    const TuningProblem p = all_cascades(threads);
    const CascadeKind kind = *parse_cascade_name("smc-smcv");
    const CostFunction cost(p, kind);
    const GainSpace space(gains_used_by(p, kind));
    const GradientEvaluation g = cost.gradient_at(space, cost.scenario_gains());
    ASSERT_TRUE(g.ok()) << g.message;
    gradients.push_back(g.gradient);
  }
  // Bit for bit: fixed slots, reduced in (scenario, sample) order.
  EXPECT_EQ(gradients[0], gradients[1]);
}

TEST(TuningGradient, NonDifferentiableCostsAreRefusedWithTheReason) {
  TuningProblem p = all_cascades("1");
  p.objective.aggregate = ScenarioAggregate::kMax;
  EXPECT_THAT(gradient_problem(p), ::testing::HasSubstr("objective.aggregate: max"));
  EXPECT_THROW(gradient_report(p, p.cascades[0]), InputError);
  p.objective.aggregate = ScenarioAggregate::kSum;
  p.robust->aggregate = SampleAggregate::kMax;
  EXPECT_THAT(gradient_problem(p), ::testing::HasSubstr("robust.aggregate: max"));
  p.robust->aggregate = SampleAggregate::kMean;
  EXPECT_EQ(gradient_problem(p), "");
  p.scenarios[1].scenario.controller.gains.switch_function = SwitchFunction::kSign;
  EXPECT_THAT(gradient_problem(p), ::testing::HasSubstr("controller.gains.switch: sign"));
  p.optimizer.algorithms = {"GN_DIRECT_L", "LD_SLSQP"};
  EXPECT_THAT(p.validate(),
              ::testing::HasSubstr("optimizer.algorithm: LD_SLSQP needs the gradient"));
  EXPECT_THROW(tune_cascade(p, p.cascades[2], 2), InputError);
  // A derivative-free chain does not need it.
  p.optimizer.algorithms = {"GN_DIRECT_L", "LN_BOBYQA"};
  EXPECT_EQ(p.validate(), "");
}

TEST(GradientChain, FindsTheBoundOptimumOfTheAnalyticPdLoop) {
  // q~_xc' = -k1 q~_xc (test_scenarios.hpp): ISE = 0.25 (1 - exp(-2 k1 T)) / (2 k1)
  // falls with k1, so the optimum is the upper bound, k1 = 5.
  const TuningProblem p =
      load("gradient_analytic",
           "scenarios: [a.yaml]\ncontroller: pd\ntune: {k1: {lower: 0.1, upper: 5}}\n"
           "optimizer: {algorithm: LD_LBFGS, threads: 1}\n",
           {{"a.yaml", analytic_scenario_yaml(10.0)}});
  const TuningResult r = tune_cascade(p, p.cascades[0], 0);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.best_values(0), 5.0);
  // Up to the 1e-5 s lag of the analytic plant: relative k1 × 1e-5.
  EXPECT_NEAR(r.best.cost, analytic_ise_xc(5.0, 10.0), 1e-4 * analytic_ise_xc(5.0, 10.0));
  EXPECT_GT(r.gradient_evaluations, 0);
  EXPECT_LT(r.evaluations, 20);
}

TEST(GradientChain, ReachesTheDerivativeFreeOptimumInFarFewerEvaluations) {
  // pd-di with an effort weight: ISE falls and effort grows with k1 and QD,
  // so the optimum is inside the box (k1 = 2.61, QD = 10.95 for 10 s).
  const std::string base =
      "scenarios: [s.yaml]\ncontroller: pd-di\n"
      "tune: {k1: {lower: 0.1, upper: 20}, QD: {lower: 0.5, upper: 50}}\n"
      "objective: {effort: 0.01}\n"
      "optimizer: {algorithm: ALGORITHMS, max_evaluations: 400, threads: 2}\n";
  const std::string scenario_text = short_paper_yaml(10.0, "pd-di");
  const TuningProblem free_problem =
      load("chain_free", replaced(base, "ALGORITHMS", "[GN_DIRECT_L, LN_BOBYQA]"),
           {{"s.yaml", scenario_text}});
  const TuningProblem gradient_problem = load(
      "chain_gradient", replaced(base, "ALGORITHMS", "[LD_SLSQP]"), {{"s.yaml", scenario_text}});
  const TuningResult free = tune_cascade(free_problem, free_problem.cascades[0], 0);
  const TuningResult grad = tune_cascade(gradient_problem, gradient_problem.cascades[0], 0);
  ASSERT_TRUE(free.found && grad.found);
  EXPECT_TRUE(grad.at_bound.empty());
  // As good as the derivative-free default to 1e-7 (measured: 0.413696141 against 0.413696144).
  EXPECT_LE(grad.best.cost, free.best.cost * (1.0 + 1e-7));
  // Measured: 11 evaluations (and as many gradients) against 219.
  EXPECT_LT(grad.evaluations + grad.gradient_evaluations, free.evaluations / 5);
  // A stationary point: in the unit box (dC/dt = v dC/dv ln(upper/lower) on
  // the log scale) the gradient is small against the cost: a step of
  // 1e-3 of the box along it changes the cost by < 1e-6 relative (measured
  // 1.3e-4 / 0.41, SLSQP stopping on ftol_rel = 1e-9).
  const CostFunction cost(gradient_problem, gradient_problem.cascades[0]);
  const GainSpace space(grad.gains);
  const GradientEvaluation g = cost.gradient(space, grad.best_values);
  ASSERT_TRUE(g.ok());
  const Eigen::VectorXd unit = g.gradient.cwiseProduct(space.value_derivatives(grad.best_values));
  EXPECT_LT(unit.cwiseAbs().maxCoeff(), 1e-3 * grad.best.cost) << unit.transpose();
  // The reported point re-simulates to its cost exactly.
  EXPECT_EQ(cost.evaluate(space, grad.best_values).cost, grad.best.cost);
}

TEST(Multistart, StartsAreTheBestDistinctPointsBestFirst) {
  // Costs 5 4 3 2 1 0.5 at points 0..5. From the best, point 5: point 4 is
  // 0.05 away (too close), point 3 0.2 (a start), point 2 0.1 - 1e-9 (too
  // close, though 0.1 + 1e-9 from point 3), point 1 and point 0 far from all.
  auto point = [](double x, double y) { return (Eigen::VectorXd(2) << x, y).finished(); };
  const std::vector<Eigen::VectorXd> units = {point(0.9, 0.9),        point(0.0, 0.0),
                                              point(0.7 - 1e-9, 0.5), point(0.8, 0.5),
                                              point(0.55, 0.5),       point(0.6, 0.5)};
  const std::vector<double> costs = {5, 4, 3, 2, 1, 0.5};
  EXPECT_EQ(multistart_starts(units, costs, 1, 0.1), (std::vector<std::size_t>{5}));
  EXPECT_EQ(multistart_starts(units, costs, 3, 0.1), (std::vector<std::size_t>{5, 3, 1}));
  EXPECT_EQ(multistart_starts(units, costs, 10, 0.1), (std::vector<std::size_t>{5, 3, 1, 0}));
  // No separation: the plain ranking; equal costs keep the earlier point first.
  EXPECT_EQ(multistart_starts(units, {1, 1, 1, 0, 2, 2}, 4, 0.0),
            (std::vector<std::size_t>{3, 0, 1, 2}));
  EXPECT_TRUE(multistart_starts({}, {}, 3, 0.1).empty());
}

TEST(Multistart, FindsTheBasinThatASingleGradientStartMisses) {
  // pd with k1 per component on both paper experiments (the 6-value problem
  // of docs/tuning.md, "Gradient chains"): from DIRECT's best point LD_SLSQP
  // stops in a basin 8 % above the best known cost; started also from the
  // next best distinct points DIRECT found, one start reaches it.
  const std::string base =
      "scenarios: [paper-exp1, paper-exp2]\ncontroller: pd\n"
      "tune: {k1: {lower: 0.1, upper: 20, per_component: true}}\n"
      "optimizer: {algorithm: [GN_DIRECT_L, LD_SLSQP], max_evaluations: 100, "
      "multistart: STARTS, threads: 2}\n";
  const TuningProblem single = load("multistart_1", replaced(base, "STARTS", "1"), {});
  const TuningProblem multi = load("multistart_3", replaced(base, "STARTS", "3"), {});
  const TuningResult one = tune_cascade(single, single.cascades[0], 0);
  const TuningResult three = tune_cascade(multi, multi.cascades[0], 0);
  ASSERT_TRUE(one.found && three.found);
  // Measured: 0.5814 against 0.5383 (the derivative-free default's 0.53832
  // after 500 evaluations).
  EXPECT_LT(three.best.cost, 0.95 * one.best.cost);
  EXPECT_LE(three.evaluations, 100);
  // One report per start of stage 2, numbered; stage 1 (DIRECT) ran once.
  ASSERT_EQ(three.stages.size(), 4u);
  EXPECT_EQ(three.stages[0].start, 0);
  for (int k = 1; k <= 3; ++k) {
    EXPECT_EQ(three.stages[k].stage, 2);
    EXPECT_EQ(three.stages[k].start, k);
    EXPECT_EQ(three.stages[k].algorithm, "LD_SLSQP");
  }
  EXPECT_EQ(stage_label(three.stages[3]), "2.3");
  // The first start is the single start's: the same run until the budget splits.
  EXPECT_EQ(one.stages[0].best_cost, three.stages[0].best_cost);
  // The reported point re-simulates to its cost exactly.
  const CostFunction cost(multi, multi.cascades[0]);
  EXPECT_EQ(cost.evaluate(GainSpace(three.gains), three.best_values).cost, three.best.cost);
}

}  // namespace
}  // namespace formtune::tuning
