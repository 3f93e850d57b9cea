// The tuner's contract: the cost is the simulated ISE, a known
// optimum is found, failures are penalized and counted, and the thread count
// does not change anything.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "formtune/formats/tuning_yaml.hpp"
#include "fixtures/test_scenarios.hpp"
#include "formtune/tuning/gains/cost.hpp"
#include "formtune/tuning/gains/tuner.hpp"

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

double sum_ise(const std::string& scenario_path, const Gains& gains, CascadeKind kind) {
  Scenario s = load_scenario(scenario_path);
  s.controller.gains = gains;
  s.controller.kind = kind;
  const SimulationResult r = simulate(s);
  EXPECT_TRUE(r.ok()) << r.message;
  return r.metrics.ise.sum();
}

TEST(TuningCost, KnownGainVectorCostsTheWeightedSumOfSimulatedIse) {
  const auto dir = test_dir("cost");
  write_file(dir / "a.yaml", short_paper_yaml(5.0, "pd-smcv"));
  write_file(dir / "b.yaml", short_paper_yaml(8.0, "pd-smcv"));
  write_file(
      dir / "tuning.yaml",
      "scenarios: [{scenario: a.yaml}, {scenario: b.yaml, weight: 2}]\n"
      "controller: pd-smcv\n"
      "tune: {k1: {lower: 0.1, upper: 20}, kV: {lower: 0.05, upper: 10, per_component: true}}\n");
  const TuningProblem p = load_tuning_file((dir / "tuning.yaml").string());
  const CascadeKind kind = p.cascades.at(0);
  const GainSpace space(gains_used_by(p, kind));
  ASSERT_EQ(space.dimension(), 3);
  const Eigen::Vector3d values(3.0, 0.7, 2.5);
  const Evaluation e = CostFunction(p, kind).evaluate(space, values);
  ASSERT_TRUE(e.ok()) << e.message;

  Gains g = p.scenarios[0].scenario.controller.gains;
  g.k1.setConstant(3.0);
  g.kV << 0.7, 2.5;
  const double a = sum_ise((dir / "a.yaml").string(), g, kind);
  const double b = sum_ise((dir / "b.yaml").string(), g, kind);
  EXPECT_DOUBLE_EQ(e.scenarios[0].cost, a);
  EXPECT_DOUBLE_EQ(e.scenarios[1].cost, b);
  EXPECT_DOUBLE_EQ(e.cost, a + 2.0 * b);
}

TEST(TuningCost, WeightsEffortAndMaxAggregate) {
  const auto dir = test_dir("cost_weights");
  write_file(dir / "a.yaml", short_paper_yaml(5.0, "pd"));
  write_file(dir / "b.yaml", short_paper_yaml(8.0, "pd"));
  write_file(dir / "tuning.yaml",
             "scenarios: [{scenario: a.yaml, weight: 3}, b.yaml]\n"
             "controller: pd\n"
             "tune: {k1: {lower: 0.1, upper: 20}}\n"
             "objective: {weights: {d1: 0, xc: 2}, aggregate: max, effort: 0.01}\n");
  const TuningProblem p = load_tuning_file((dir / "tuning.yaml").string());
  const Evaluation e = CostFunction(p, p.cascades[0]).evaluate_scenario_gains();
  ASSERT_TRUE(e.ok());
  std::vector<double> expected;
  for (const char* f : {"a.yaml", "b.yaml"}) {
    const SimulationResult r = simulate(load_scenario((dir / f).string()));
    const Vec6& ise = r.metrics.ise;
    expected.push_back(ise.sum() - ise(0) + ise(3) + 0.01 * r.metrics.effort);
  }
  EXPECT_DOUBLE_EQ(e.cost, std::max(3.0 * expected[0], expected[1]));
}

TEST(TuningSearch, FindsTheAnalyticOptimumOfOneGain) {
  // ISE_xc(k1) = 0.25 (1 - exp(-2 k1 T)) / (2 k1) decreases in k1: the optimum
  // is the upper bound, 4, with cost 1/32.
  const double T = 10.0;
  const TuningProblem p = load("analytic",
                               "scenarios: [{scenario: s.yaml}]\ncontroller: pd\n"
                               "tune: {k1: {lower: 0.2, upper: 4, scale: log}}\n"
                               "optimizer: {max_evaluations: 60, threads: 1}\n",
                               {{"s.yaml", analytic_scenario_yaml(T)}});
  const TuningResult r = tune_cascade(p, p.cascades[0], 0);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.status, TuningStatus::kOk);
  EXPECT_TRUE(r.message.empty());
  // The initial gains (k1 = 1) cost the analytic value too.
  EXPECT_NEAR(r.initial.cost, analytic_ise_xc(1.0, T), 1e-3 * analytic_ise_xc(1.0, T));
  EXPECT_NEAR(r.best_values(0), 4.0, 1e-6);
  EXPECT_NEAR(r.best.cost, analytic_ise_xc(4.0, T), 1e-3 * analytic_ise_xc(4.0, T));
  EXPECT_LE(r.evaluations, 60);
  EXPECT_EQ(r.failed_evaluations(), 0);
}

TEST(TuningSearch, PerComponentGainsReachEveryBound) {
  // Each component of q~ decays at its own k1_j; only xc has an error, so only
  // k1_xc matters, and it ends at its upper bound.
  const TuningProblem p =
      load("per_component",
           "scenarios: [s.yaml]\ncontroller: pd\n"
           "tune: {k1: {lower: 0.5, upper: [2, 2, 2, 3, 2, 2], per_component: true}}\n"
           "optimizer: {algorithm: LN_BOBYQA, max_evaluations: 80, threads: 2}\n",
           {{"s.yaml", analytic_scenario_yaml(6.0)}});
  const TuningResult r = tune_cascade(p, p.cascades[0], 0);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.best_values(3), 3.0, 1e-4);
  EXPECT_NEAR(r.best.cost, analytic_ise_xc(3.0, 6.0), 2e-3 * analytic_ise_xc(3.0, 6.0));
}

TEST(TuningFailures, FailedSimulationsArePenalizedAndCounted) {
  // Sampled PD with Ts = 0.5 s: with large k1 the robots are thrown about
  // and the integrator gives up between samples.
  const TuningProblem p =
      load("failures",
           "scenarios: [s.yaml]\ncontroller: pd\n"
           "tune: {k1: {lower: 0.1, upper: 1000}}\n"
           "optimizer: {algorithm: [GN_DIRECT_L, LN_BOBYQA], max_evaluations: 40, threads: 2}\n",
           {{"s.yaml", analytic_scenario_yaml(20.0, 0.4, 0.5)}});
  const CascadeKind kind = p.cascades[0];
  CostFunction cost(p, kind);
  cost.set_penalty_base(7.0);
  const GainSpace space(gains_used_by(p, kind));
  const Evaluation bad = cost.evaluate(space, Eigen::VectorXd::Constant(1, 1000.0));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status, SimulationStatus::kInterrupted);
  EXPECT_EQ(bad.failed_simulations, 1);
  EXPECT_GE(bad.cost, 7.0);  // P = P0 (1 + lost fraction)
  EXPECT_LE(bad.cost, 14.0);
  EXPECT_THAT(bad.message, ::testing::HasSubstr("s.yaml"));

  std::vector<Evaluation> seen;
  TuneOptions options;
  options.on_evaluation = [&](const EvaluationRecord& rec) { seen.push_back(*rec.evaluation); };
  const TuningResult r = tune_cascade(p, kind, 0, options);
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(r.best.ok());
  int failed = 0;
  for (const Evaluation& e : seen) {
    if (e.ok()) continue;
    ++failed;
    EXPECT_GE(e.cost, r.penalty_base);
    EXPECT_GT(e.cost, r.best.cost);
  }
  EXPECT_GT(failed, 0);
  EXPECT_EQ(r.failed_evaluations(), failed);
  EXPECT_EQ(static_cast<int>(seen.size()), r.evaluations);
  EXPECT_DOUBLE_EQ(r.penalty_base, 1000.0 * r.initial.cost);
}

TEST(TuningThreads, ResultsDoNotDependOnTheThreadCount) {
  const std::string tuning =
      "scenarios: [a.yaml, {scenario: b.yaml, weight: 0.5}]\ncontroller: [pd-smcv, smc]\n"
      "tune: {k1: {lower: 0.1, upper: 20}, kV: {lower: 0.05, upper: 10}, delta_c: {lower: 0.1, "
      "upper: 3}}\n"
      "robust: {samples: 3, phi_spread: 0.3, seed: 7}\n"
      "optimizer: {algorithm: [GN_CRS2_LM, LN_SBPLX], max_evaluations: 14, threads: THREADS}\n";
  std::vector<std::vector<double>> histories;
  std::vector<std::vector<TuningResult>> results;
  for (const char* threads : {"1", "2", "5"}) {
    std::string text = tuning;
    text.replace(text.find("THREADS"), 7, threads);
    const TuningProblem p =
        load(std::string("threads") + threads, text,
             {{"a.yaml", short_paper_yaml(3.0, "pd")}, {"b.yaml", short_paper_yaml(4.0, "pd")}});
    std::vector<double> history;
    TuneOptions options;
    options.on_evaluation = [&](const EvaluationRecord& rec) {
      history.push_back(rec.evaluation->cost);
    };
    results.push_back(tune(p, options));
    histories.push_back(history);
  }
  for (std::size_t t = 1; t < results.size(); ++t) {
    EXPECT_EQ(histories[t], histories[0]);
    ASSERT_EQ(results[t].size(), 2u);
    for (std::size_t c = 0; c < 2; ++c) {
      EXPECT_EQ(results[t][c].best.cost, results[0][c].best.cost);
      EXPECT_EQ(results[t][c].best_values, results[0][c].best_values);
      EXPECT_EQ(results[t][c].evaluations, results[0][c].evaluations);
    }
  }
}

TEST(TuningRobust, PlantSamplesAreCommonRandomNumbersFromTheSeed) {
  const TuningProblem p =
      load("robust",
           "scenarios: [a.yaml, b.yaml]\ncontroller: pd\n"
           "tune: {k1: {}}\nrobust: {samples: 4, phi_spread: 0.2, seed: 11}\n",
           {{"a.yaml", short_paper_yaml(2.0, "pd")}, {"b.yaml", short_paper_yaml(2.0, "pd")}});
  const auto plants = draw_plants(p);
  ASSERT_EQ(plants.size(), 2u);
  ASSERT_EQ(plants[0].size(), 4u);
  // Sample k's factors are uniforms 6k…6k+5 of mt19937_64(seed), (x >> 11) 2^-53.
  std::mt19937_64 engine(11);
  const Phi phi = p.scenarios[0].scenario.robot.phi;
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 6; ++i) {
      const double u = static_cast<double>(engine() >> 11) * 0x1.0p-53;
      EXPECT_DOUBLE_EQ(plants[0][k](i), phi(i) * (1.0 + 0.2 * (2.0 * u - 1.0)));
      EXPECT_EQ(plants[1][k](i), plants[0][k](i));
    }
  EXPECT_EQ(draw_plants(p), plants);
  // The default bounds are a decade either side of the start (k1's geometric mean).
  EXPECT_NEAR(p.tune[0].lower(0), std::pow(10.0, 1.0 / 6.0) / 10.0, 1e-12);
  EXPECT_NEAR(p.tune[0].upper(0), std::pow(10.0, 1.0 / 6.0) * 10.0, 1e-12);
}

TEST(TuningFile, InlineScenarioPathsStartBesideTheTuningFile) {
  // An inline scenario's `from:` keys are relative to the tuning file, as in a
  // scenario file, not to the working directory (the test runs elsewhere).
  std::string scenario = short_paper_yaml(2.0, "pd");
  const std::string phi = "phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]";
  scenario.replace(scenario.find(phi), phi.size(), "phi: {from: robot.yaml}");
  std::string indented;  // the scenario under `- scenario:`
  for (std::size_t at = 0; at < scenario.size();) {
    const std::size_t end = scenario.find('\n', at);
    indented += "      " + scenario.substr(at, end - at + 1);
    at = end + 1;
  }
  const TuningProblem p = load(
      "inline_from", "scenarios:\n  - scenario:\n" + indented + "controller: pd\ntune: {k1: {}}\n",
      {{"robot.yaml", "phi: [0.3, 0.25, -0.01, 1.0, 0.001, 1.05]\n"}});
  ASSERT_EQ(p.scenarios.size(), 1u);
  EXPECT_EQ(p.scenarios[0].scenario.robot.phi(0), 0.3);
  EXPECT_EQ(p.scenarios[0].scenario.robot.phi(5), 1.05);
}

TEST(TuningRobust, FromARobotFileWithoutCovarianceIsRefused) {
  try {
    load("robust_no_cov",
         "scenarios: [a.yaml]\ncontroller: pd\ntune: {k1: {}}\nrobust: {samples: 5, from: "
         "robot.yaml}\n",
         {{"a.yaml", short_paper_yaml(2.0, "pd")},
          {"robot.yaml", "phi: [0.3, 0.25, -0.01, 1.0, 0.001, 1.05]\n"}});
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("robot.yaml: covariance: required key is missing"));
  }
}

TEST(TuningRobust, FromAnIdentifiedRobotFile) {
  // A covariance that only spreads phi4: every sample keeps the other five.
  const TuningProblem p =
      load("robust_from",
           "scenarios: [a.yaml]\ncontroller: pd\ntune: {k1: {}}\n"
           "robust: {samples: 5, from: robot.yaml, seed: 3}\n",
           {{"a.yaml", short_paper_yaml(2.0, "pd")},
            {"robot.yaml",
             "phi: [0.3, 0.25, -0.01, 1.0, 0.001, 1.05]\n"
             "std_error: [null, null, null, 0.05, null, null]\n"
             "covariance: [[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0],\n"
             "             [0,0,0,0.0025,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0]]\n"}});
  const auto plants = draw_plants(p);
  ASSERT_EQ(plants[0].size(), 5u);
  bool spread = false;
  for (const Phi& phi : plants[0]) {
    EXPECT_NEAR(phi(0), 0.3, 1e-15);
    EXPECT_NEAR(phi(5), 1.05, 1e-15);
    EXPECT_LT(std::abs(phi(3) - 1.0), 0.05 * 6);
    spread = spread || phi(3) != 1.0;
  }
  EXPECT_TRUE(spread);
  const Evaluation e = CostFunction(p, p.cascades[0]).evaluate_scenario_gains();
  EXPECT_TRUE(e.ok()) << e.message;
}

TEST(TuningSearch, InterruptionReportsTheBestSoFar) {
  const TuningProblem p = load("interrupt",
                               "scenarios: [s.yaml]\ncontroller: [pd, pd-di]\n"
                               "tune: {k1: {lower: 0.2, upper: 4}}\n"
                               "optimizer: {max_evaluations: 50}\n",
                               {{"s.yaml", analytic_scenario_yaml(3.0)}});
  std::atomic<bool> stop{false};
  TuneOptions options;
  options.stop = &stop;
  int seen = 0;
  options.on_evaluation = [&](const EvaluationRecord&) {
    if (++seen == 5) stop.store(true);
  };
  const auto results = tune(p, options);
  ASSERT_EQ(results.size(), 1u);  // pd-di is never started
  EXPECT_EQ(results[0].status, TuningStatus::kInterrupted);
  EXPECT_STREQ(status_name(results[0].status), "interrupted");
  EXPECT_THAT(results[0].message, ::testing::HasSubstr("stopped after"));
  EXPECT_EQ(results[0].evaluations, 5);
  ASSERT_TRUE(results[0].found);
  EXPECT_LE(results[0].best.cost, results[0].initial.cost);
  EXPECT_EQ(results[0].stages.back().status, "interrupted");
}

TEST(TuningSearch, ACascadeWithoutTunedGainsKeepsItsGains) {
  const TuningProblem p = load("nothing",
                               "scenarios: [s.yaml]\ncontroller: [pd, pd-di]\n"
                               "tune: {QD: {lower: 1, upper: 20}}\n"
                               "optimizer: {algorithm: LN_BOBYQA, max_evaluations: 10}\n",
                               {{"s.yaml", analytic_scenario_yaml(2.0)}});
  const auto results = tune(p);
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].status, TuningStatus::kNothingToTune);
  EXPECT_STREQ(status_name(results[0].status), "nothing to tune");
  EXPECT_EQ(results[0].evaluations, 1);
  EXPECT_EQ(results[1].status, TuningStatus::kOk);
  EXPECT_EQ(results[1].variables.size(), 1u);
}

TEST(TuningSpace, LogAndLinearMapsRoundTrip) {
  TunedGain k1{"k1", false, Scale::kLog, Eigen::VectorXd::Constant(1, 0.1),
               Eigen::VectorXd::Constant(1, 10.0)};
  TunedGain kv{"kV", true, Scale::kLinear, Eigen::Vector2d(1, 2), Eigen::Vector2d(3, 6)};
  const GainSpace space({k1, kv});
  ASSERT_EQ(space.dimension(), 3);
  const double unit[3] = {0.5, 0.25, 1.0};
  const Eigen::VectorXd v = space.values_of_unit(unit);
  EXPECT_NEAR(v(0), 1.0, 1e-12);  // geometric middle of [0.1, 10]
  EXPECT_NEAR(v(1), 1.5, 1e-12);
  EXPECT_EQ(v(2), 6.0);
  const Eigen::VectorXd back = space.unit_of_values(v);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(back(i), unit[i], 1e-12);
  Gains g;
  EXPECT_FALSE(space.represents(g));  // the paper's k1 = [1 1 2 5 1 1] is not one shared value
  g.k1.setConstant(2.0);
  g.kV << 1.5, 3.0;
  EXPECT_TRUE(space.represents(g));
  EXPECT_EQ(space.variables()[1].column, "kV_u");
}

}  // namespace
}  // namespace formtune::tuning
