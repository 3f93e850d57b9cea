// Two things a user must be told about a tuning result: tuned values that
// ended on (or near) a bound of the box, where the optimum may lie outside
// it, and how spread the robust plants are — with `robust.inflate` widening
// an identified covariance by a known factor.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>

#include "formtune/formats/result_output.hpp"
#include "formtune/formats/tuning_json.hpp"
#include "formtune/formats/tuning_yaml.hpp"
#include "formtune/reports/tuning_report.hpp"
#include "formtune/tuning/gains/cost.hpp"
#include "formtune/tuning/gains/tuner.hpp"
#include "fixtures/test_scenarios.hpp"

namespace formtune::tuning {
namespace {

using formtune::testing::analytic_scenario_yaml;
using formtune::testing::short_paper_yaml;
using formtune::testing::test_dir;
using formtune::testing::write_file;
using ::testing::HasSubstr;

TuningProblem load(const std::string& name, const std::string& tuning_yaml,
                   const std::vector<std::pair<std::string, std::string>>& files) {
  const auto dir = test_dir(name);
  for (const auto& [file, text] : files) write_file(dir / file, text);
  write_file(dir / "tuning.yaml", tuning_yaml);
  return load_tuning_file((dir / "tuning.yaml").string());
}

TEST(BoundContacts, NearMeansWithinOneThousandthOfAFaceOfTheUnitBox) {
  TunedGain k1{"k1", false, Scale::kLog, Eigen::VectorXd::Constant(1, 0.1),
               Eigen::VectorXd::Constant(1, 10.0)};
  TunedGain kV{"kV", true, Scale::kLinear, Eigen::VectorXd::Constant(2, 1.0),
               Eigen::VectorXd::Constant(2, 2.0)};
  const GainSpace space({k1, kV});
  ASSERT_EQ(space.dimension(), 3);
  auto contacts_at = [&](double t0, double t1, double t2) {
    const double unit[3] = {t0, t1, t2};
    return bound_contacts(space, space.values_of_unit(unit));
  };
  // Inside by 2e-3 on every face: nothing flagged.
  EXPECT_TRUE(contacts_at(2e-3, 1.0 - 2e-3, 0.5).empty());
  // Within 1e-3 (on a log scale: of the two decades), and on the bounds exactly.
  const auto c = contacts_at(0.5e-3, 1.0, 1.0 - 0.5e-3);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].column, "k1");
  EXPECT_FALSE(c[0].upper);
  EXPECT_DOUBLE_EQ(c[0].bound, 0.1);
  EXPECT_NEAR(c[0].value, 0.1 * std::pow(100.0, 0.5e-3), 1e-15);
  EXPECT_EQ(c[1].column, "kV_u");
  EXPECT_TRUE(c[1].upper);
  EXPECT_EQ(c[1].value, 2.0);
  EXPECT_EQ(c[2].column, "kV_w");
  EXPECT_TRUE(c[2].upper);
  EXPECT_NEAR(c[2].value, 2.0 - 0.5e-3, 1e-15);
}

TEST(BoundContacts, AnOptimumOutsideTheBoxIsFlaggedInTheTableTheJsonAndTheHint) {
  // ISE_xc = 0.25 (1 - exp(-2 k1 T)) / (2 k1) falls as k1 grows: with k1 in
  // [0.2, 2] the best point is the upper bound.
  const TuningProblem p = load("at_bound",
                               "scenarios: [s.yaml]\ncontroller: pd\n"
                               "tune: {k1: {lower: 0.2, upper: 2}}\n"
                               "optimizer: {max_evaluations: 60, threads: 1}\n",
                               {{"s.yaml", analytic_scenario_yaml(3.0)}});
  const std::vector<TuningResult> results = tune(p);
  ASSERT_EQ(results.size(), 1u);
  const TuningResult& r = results[0];
  ASSERT_TRUE(r.found);
  ASSERT_EQ(r.at_bound.size(), 1u);
  EXPECT_EQ(r.at_bound[0].column, "k1");
  EXPECT_TRUE(r.at_bound[0].upper);
  EXPECT_GE(r.best_values(0), 2.0 * std::pow(10.0, -1e-3));  // within 1e-3 of the decade
  EXPECT_EQ(r.at_bound[0].value, r.best_values(0));

  const nlohmann::json json = tuning_json(p, results, "");
  EXPECT_EQ(json["results"][0]["at_bound"], nlohmann::json::array({"k1"}));
  std::ostringstream table;
  write_tuning_report(table, "tuning.yaml", p, results, "");
  EXPECT_THAT(table.str(),
              HasSubstr("at a bound      k1 = " + format_number(r.best_values(0)) + " (upper 2)"));
  EXPECT_THAT(
      table.str(),
      HasSubstr("the optimum may lie outside the box: widen tune.k1.upper, then tune again"));
}

TEST(BoundContacts, AnInteriorOptimumIsNotFlagged) {
  // With an effort weight the cost is about 0.125 / k1 + 0.01 E(k1), and the
  // effort E grows like 5.5 k1 (simulated: E = 4.6, 16, 55 at k1 = 1, 3, 10),
  // so the minimum is near k1 = 1.5, well inside [0.2, 200] on the log scale.
  const TuningProblem p = load("interior",
                               "scenarios: [s.yaml]\ncontroller: pd\n"
                               "tune: {k1: {lower: 0.2, upper: 200}}\n"
                               "objective: {effort: 0.01}\n"
                               "optimizer: {max_evaluations: 60, threads: 1}\n",
                               {{"s.yaml", analytic_scenario_yaml(3.0)}});
  const std::vector<TuningResult> results = tune(p);
  ASSERT_TRUE(results[0].found);
  const GainSpace space(results[0].gains);
  const double t = space.unit_of_values(results[0].best_values)(0);
  EXPECT_GT(t, 10 * kNearBoundUnit);
  EXPECT_LT(t, 1.0 - 10 * kNearBoundUnit);
  EXPECT_TRUE(results[0].at_bound.empty());
  EXPECT_EQ(tuning_json(p, results, "")["results"][0]["at_bound"], nlohmann::json::array());
  std::ostringstream table;
  write_tuning_report(table, "tuning.yaml", p, results, "");
  EXPECT_THAT(table.str(), ::testing::Not(HasSubstr("at a bound")));
}

/// An identified-robot file with a full (correlated) covariance.
const char* kRobotFile =
    "phi: [0.4, 0.3, -0.02, 1.0, 0.001, 1.0]\n"
    "covariance:\n"
    "  - [1.0e-4, 2.0e-5, 0, 1.0e-5, 0, 0]\n"
    "  - [2.0e-5, 4.0e-5, 0, 0, 0, 5.0e-6]\n"
    "  - [0, 0, 1.0e-6, 0, 0, 0]\n"
    "  - [1.0e-5, 0, 0, 2.5e-3, 0, 0]\n"
    "  - [0, 0, 0, 0, 1.0e-8, 0]\n"
    "  - [0, 5.0e-6, 0, 0, 0, 9.0e-4]\n";

TuningProblem inflated(const std::string& name, double inflate, int samples) {
  std::ostringstream yaml;
  yaml << "scenarios: [a.yaml]\ncontroller: pd\ntune: {k1: {}}\n"
       << "robust: {samples: " << samples << ", from: robot.yaml, seed: 5"
       << (inflate == 1.0 ? std::string() : ", inflate: " + std::to_string(inflate)) << "}\n";
  return load(name, yaml.str(),
              {{"a.yaml", short_paper_yaml(2.0, "pd")}, {"robot.yaml", kRobotFile}});
}

TEST(RobustFrom, APathThatIsNoFileSaysWhatItIs) {
  for (const auto& [from, reason] : {std::pair<std::string, std::string>{"/tmp", "a directory"},
                                     {"/dev/zero", "not a regular file (a device, FIFO or socket)"},
                                     {"missing.yaml", "no such file"}}) {
    try {
      load("robust_from",
           "scenarios: [a.yaml]\ncontroller: pd\ntune: {k1: {}}\nrobust: {from: " + from + "}\n",
           {{"a.yaml", short_paper_yaml(2.0, "pd")}});
      ADD_FAILURE() << "accepted robust.from: " << from;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("robust.from: expected an identified-robot file (relative "
                                      "to this file), got '" +
                                      from + "': " + reason));
    }
  }
}

TEST(RobustInflate, IsBoundedAndAWideSpreadPrintsShortLines) {
  // Beyond 1e6 x the covariance (1000 x the standard errors) the draws say
  // nothing about the robot: refused, naming the key.
  try {
    inflated("inflate_huge", 2e6, 16);
    ADD_FAILURE() << "accepted inflate 2e6";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("robust.inflate: expected a number in (0, 1e6], got "));
  }
  // At the bound the spread is thousands of percent, and the table's rows
  // stay short (at 1e308 they were 387 characters of digits).
  const TuningProblem wide = inflated("inflate_wide", 1e6, 16);
  const std::string text = plant_spread_text(wide, false);
  std::istringstream lines(text);
  int rows = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.find("  phi") == std::string::npos) continue;  // the head names a file
    EXPECT_LT(line.size(), 100u) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 6) << text;
}

TEST(RobustInflate, ScalesTheDeviationsBySqrtKOnTheSameNormals) {
  // Same seed, and no draw is redrawn (phi1, phi2 are > 50 sigma from 0 even
  // at K = 9): every draw is mean + sqrt(K) (draw at K = 1 - mean), to rounding.
  const auto one = draw_plants(inflated("inflate1", 1.0, 200))[0];
  const auto nine = draw_plants(inflated("inflate9", 9.0, 200))[0];
  const TuningProblem p = inflated("inflate9", 9.0, 200);
  const Phi mean = p.robust->from->mean;
  ASSERT_EQ(one.size(), nine.size());
  for (std::size_t k = 0; k < one.size(); ++k)
    for (int i = 0; i < 6; ++i)
      EXPECT_NEAR(nine[k](i) - mean(i), 3.0 * (one[k](i) - mean(i)), 1e-13) << k << " " << i;
}

TEST(RobustInflate, TheSampleCovarianceIsKTimesTheFileCovariance) {
  // N draws of a normal: each element of the sample covariance S has standard
  // deviation sqrt((C_ii C_jj + C_ij^2) / (N - 1)) around C = K Σ. With
  // N = 20000 that is under 1.5 % of sqrt(C_ii C_jj); 5 of those standard
  // deviations bound each of the 21 elements (a chance failure would be
  // 21 × 6e-7 for a seed picked blindly; the seed is fixed, so the result is
  // too).
  const int n = 20000;
  const double K = 9.0;
  const TuningProblem p = inflated("inflate_cov", K, n);
  const auto draws = draw_plants(p)[0];
  ASSERT_EQ(static_cast<int>(draws.size()), n);
  Phi mean = Phi::Zero();
  for (const Phi& phi : draws) mean += phi / n;
  Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Zero();
  for (const Phi& phi : draws) S += (phi - mean) * (phi - mean).transpose() / (n - 1);
  const Eigen::Matrix<double, 6, 6> C = K * p.robust->from->covariance;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j <= i; ++j) {
      const double sd = std::sqrt((C(i, i) * C(j, j) + C(i, j) * C(i, j)) / (n - 1));
      EXPECT_NEAR(S(i, j), C(i, j), 5.0 * sd) << "S(" << i << "," << j << ")";
    }
  // And the mean is the file's phi: within 5 standard errors sqrt(C_ii / N).
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(mean(i), p.robust->from->mean(i), 5.0 * std::sqrt(C(i, i) / n));
}

TEST(RobustInflate, IsAFactorGreaterThanZero) {
  for (const char* bad : {"0", "-1", ".inf", "nine"}) {
    try {
      load("inflate_bad",
           std::string("scenarios: [a.yaml]\ncontroller: pd\ntune: {k1: {}}\n") +
               "robust: {from: robot.yaml, inflate: " + bad + "}\n",
           {{"a.yaml", short_paper_yaml(2.0, "pd")}, {"robot.yaml", kRobotFile}});
      ADD_FAILURE() << "inflate " << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("tuning.yaml: robust.inflate: expected a")) << bad;
    }
  }
}

TEST(RobustInflate, TheOutputSaysHowSpreadTheDrawnPlantsAre) {
  const TuningProblem p = inflated("inflate_out", 9.0, 16);
  const auto draws = draw_plants(p)[0];
  const auto spread = plant_spread(p);
  ASSERT_TRUE(spread);
  EXPECT_EQ(spread->samples, 16);
  for (int i = 0; i < 6; ++i) {
    double lo = draws[0](i), hi = draws[0](i);
    for (const Phi& phi : draws) lo = std::min(lo, phi(i)), hi = std::max(hi, phi(i));
    EXPECT_EQ(spread->min(i), lo);
    EXPECT_EQ(spread->max(i), hi);
  }
  EXPECT_EQ(spread->nominal, p.robust->from->mean);
  // phi1 (sd 0.01 × 3) and phi2 (sd 0.0063 × 3) spread over some percent.
  EXPECT_LT(spread->min(0), 0.4);
  EXPECT_GT(spread->max(0), 0.4);

  const std::vector<TuningResult> results = {};
  const nlohmann::json json = tuning_json(p, results, "");
  EXPECT_EQ(json["plants"]["samples"], 16);
  EXPECT_EQ(json["plants"]["inflate"], 9.0);
  EXPECT_EQ(json["plants"]["phi"]["phi1"]["min"].get<double>(), spread->min(0));
  EXPECT_EQ(json["plants"]["phi"]["phi2"]["max"].get<double>(), spread->max(1));
  const std::string text = plant_spread_text(p, false);
  EXPECT_THAT(text, HasSubstr("16 plant samples, phi ~ Normal(phi, 9 x covariance) of "));
  EXPECT_THAT(text, HasSubstr("phi1"));
  EXPECT_THAT(text, HasSubstr(format_number(spread->min(0))));
  EXPECT_THAT(text, HasSubstr(format_number(spread->max(1))));
  // Without robust there is nothing to say.
  const TuningProblem plain =
      load("no_robust", "scenarios: [a.yaml]\ncontroller: pd\ntune: {k1: {}}\n",
           {{"a.yaml", short_paper_yaml(2.0, "pd")}});
  EXPECT_FALSE(plant_spread(plain));
  EXPECT_FALSE(tuning_json(plain, results, "").contains("plants"));
}

}  // namespace
}  // namespace formtune::tuning
