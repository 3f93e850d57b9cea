// The exact derivatives of ISE and effort with respect to the gains
// (simulation/sensitivity.hpp) against central finite differences of
// simulate() at tightened tolerances: all six cascades, both modes, with a
// disturbance inside the run and a command saturation that binds.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "formtune/models/errors.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/sensitivity.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune {
namespace {

struct Case {
  std::string cascade;
  bool sampled;
};

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string n = info.param.cascade + (info.param.sampled ? "_sampled" : "_continuous");
  for (char& c : n)
    if (c == '-') c = '_';
  return n;
}

/// paper-exp2 shortened to 8 s with the disturbance at 4 s (between two
/// samples in sampled mode) and, if `saturated`, a saturation that binds in
/// the first second (the start asks for up to 4.8 m/s and 6.5 rad/s,
/// docs/model.md §5.6).
Scenario scenario_for(const Case& c, bool saturated = true) {
  Scenario s = load_scenario("paper-exp2", c.cascade);
  s.simulation.duration_s = 8.0;
  s.disturbance->time_s = c.sampled ? 4.025 : 4.0;
  s.disturbance->factor = Phi::Constant(1.5);
  if (saturated) s.robot.saturation = Saturation{1.5, 3.0};
  if (c.sampled) s.simulation.sample_time_s = 0.05;
  // A wider switch so that the sampled *-smcv loops do not chatter
  // (docs/model.md §5.6): a chattering discrete loop has no smooth cost.
  s.controller.gains.switch_width = Vec2::Constant(0.5);
  return s;
}

/// Every gain the cascade uses, shared and per component.
std::vector<GainParameter> parameters_for(CascadeKind kind) {
  std::vector<GainParameter> p;
  if (kind.outer == OuterLaw::kPd) {
    p.push_back({"k1", -1});
    p.push_back({"k1", 3});
  } else {
    p.push_back({"lambda_pF", -1});
    p.push_back({"lambda_iF", 0});
    p.push_back({"delta_c", 4});
    p.push_back({"boundary_F", -1});
  }
  if (kind.inner == InnerLaw::kDi) {
    p.push_back({"QD", 0});
    p.push_back({"QD", 1});
  } else if (kind.inner == InnerLaw::kSmcv) {
    p.push_back({"lambda_pV", -1});
    p.push_back({"lambda_iV", 1});
    p.push_back({"kV", 0});
    p.push_back({"switch_width", -1});
  }
  return p;
}

/// The scenario with parameter p moved by dv.
Scenario moved(Scenario s, const GainParameter& p, double dv) {
  const GainRef ref = gain_by_name(s.controller.gains, p.gain);
  for (int k = 0; k < ref.size; ++k)
    if (p.component < 0 || p.component == k) ref.data[k] += dv;
  return s;
}

/// Checks the derivatives of sum(ISE) and sum(ISE) + 0.01 effort against
/// central differences of simulate() at 1000x tighter tolerances
/// (docs/model.md §8: the metrics then carry ~1e-11 relative error) with a
/// relative step of 1e-4, to `relative` of the difference, or, for an entry
/// that hardly moves the cost, to 1e-6 C / v (C the cost, v the gain): the
/// differences' rounding is ~1e-11 C / (1e-4 v) = 1e-7 C / v, which for an
/// entry whose elasticity v dC/dv is below 1e-3 is more than 1e-4 of it
/// (measured: lambda_iF[0] of smc-smcv, elasticity ~5e-4, gives differences
/// 1.4e-5, 1.4e-4 and 2.8e-3 from the derivative at relative steps 1e-3,
/// 1e-4 and 1e-5, while the derivative moves by 1.6e-7 when its own
/// tolerances are tightened 1000x).
void expect_matches_differences(const Scenario& s, double relative) {
  const std::vector<GainParameter> params = parameters_for(s.controller.kind);
  const MetricSensitivities m = simulate_sensitivities(s, params);
  ASSERT_TRUE(m.run.ok()) << m.run.message;
  Scenario tight = s;
  tight.simulation.rtol *= 1e-3;
  tight.simulation.atol *= 1e-3;
  const double w_effort = 0.01;
  for (std::size_t i = 0; i < params.size(); ++i) {
    const double* v = gain_by_name(s.controller.gains, params[i].gain);
    const double h = 1e-4 * v[std::max(params[i].component, 0)];
    const SimulationResult plus = simulate(moved(tight, params[i], h));
    const SimulationResult minus = simulate(moved(tight, params[i], -h));
    ASSERT_TRUE(plus.ok() && minus.ok()) << plus.message << minus.message;
    const double fd_ise = (plus.metrics.ise.sum() - minus.metrics.ise.sum()) / (2.0 * h);
    const double fd_effort = (plus.metrics.effort - minus.metrics.effort) / (2.0 * h);
    const double ad_ise = m.ise.col(static_cast<Eigen::Index>(i)).sum();
    const double ad_effort = m.effort(static_cast<Eigen::Index>(i));
    const std::string what = params[i].gain + "[" + std::to_string(params[i].component) + "]";
    const double v_i = std::abs(v[std::max(params[i].component, 0)]);
    const double ise = 0.5 * (plus.metrics.ise.sum() + minus.metrics.ise.sum());
    const double cost = ise + w_effort * 0.5 * (plus.metrics.effort + minus.metrics.effort);
    EXPECT_NEAR(ad_ise, fd_ise, std::max(relative * std::abs(fd_ise), 1e-6 * ise / v_i)) << what;
    EXPECT_NEAR(ad_ise + w_effort * ad_effort, fd_ise + w_effort * fd_effort,
                std::max(relative * std::abs(fd_ise + w_effort * fd_effort), 1e-6 * cost / v_i))
        << what;
  }
}

class SensitivityTest : public ::testing::TestWithParam<Case> {};

TEST_P(SensitivityTest, MatchesCentralDifferencesWhereTheCostIsSmooth) {
  // Smooth: sampled mode with the saturation binding (the clamp acts at the
  // samples only; between them the plant is smooth under the held command),
  // continuous mode without it. Relative 1e-4: the differences' truncation
  // is ~1e-8 relative and their rounding ~1e-11 / 1e-4 = 1e-7; the
  // derivatives carry the run's own tolerance (1e-8). A wrong term (a
  // missing Udot_c sensitivity, sensitivities dropped at the disturbance
  // restart, a clamp passed through) is off by far more.
  expect_matches_differences(scenario_for(GetParam(), GetParam().sampled), 1e-4);
}

TEST_P(SensitivityTest, MatchesCentralDifferencesWithABindingSaturation) {
  // Continuous mode with the clamp binding: the cost is differentiable but
  // only once (the clamp's kinks), and CVODES steps over the kinks without
  // locating them, so the computed cost is not smooth in the gains at the
  // tolerance level: central differences then carry errors of ~1e-4
  // relative (measured: steps of 1e-3, 1e-4, 1e-5 give differences 1e-4 to
  // 2e-3 apart), while the derivative itself moves by < 1e-9 relative when
  // its own tolerances are tightened 1000x. Hence 3e-3 here; the smooth
  // case above holds 1e-4.
  expect_matches_differences(scenario_for(GetParam(), true), GetParam().sampled ? 1e-4 : 3e-3);
}

TEST_P(SensitivityTest, MatchesCentralDifferencesOnAWaypointPath) {
  // docs/model.md §3.7: the centroid on a waypoint path (a planner's S-bend,
  // 9 uneven rows over 0-8 s, heading tangent), no saturation, so the cost
  // is smooth: the spline's exact derivatives feed qdot_d, qddot_d and the
  // heading's, and a wrong one (a missing third derivative in thetad'') is
  // off by far more than 1e-4.
  Scenario s = scenario_for(GetParam(), false);
  const std::vector<double> t = {0, 0.7, 2, 3.1, 4, 5.2, 6, 7.3, 8};
  std::vector<double> x, y;
  for (const double ti : t) {
    x.push_back(10.0 + 0.12 * ti + 0.05 * std::sin(0.9 * ti));
    y.push_back(0.3 + 0.2 * ti - 0.004 * ti * ti * ti);
  }
  s.reference.type = PathType::kWaypoints;
  s.reference.waypoints = std::make_shared<const WaypointPath>(t, x, y);
  ASSERT_EQ(s.validate(), "");
  expect_matches_differences(s, 1e-4);
}

TEST_P(SensitivityTest, TheRunIsTheSimulation) {
  // The sensitivity run integrates the same loop: its ISE agrees with
  // simulate()'s to the tolerance (continuous: other steps, as the
  // sensitivities are under error control too, so 1e-5 relative, the
  // accuracy of docs/model.md §8; sampled: the same steps on Jets, whose
  // division rounds differently).
  const Scenario s = scenario_for(GetParam());
  const MetricSensitivities m = simulate_sensitivities(s, parameters_for(s.controller.kind));
  const SimulationResult r = simulate(s);
  ASSERT_TRUE(m.run.ok() && r.ok());
  for (int j = 0; j < 6; ++j)
    EXPECT_NEAR(m.run.metrics.ise(j), r.metrics.ise(j), 1e-5 * r.metrics.ise(j) + 1e-12) << j;
  EXPECT_NEAR(m.run.metrics.effort, r.metrics.effort, 1e-5 * r.metrics.effort);
}

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (const auto name : kCascadeNames)
    for (const bool sampled : {false, true}) cases.push_back({std::string(name), sampled});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(AllCascades, SensitivityTest, ::testing::ValuesIn(all_cases()), case_name);

TEST(SensitivityProblem, RefusesTheNonSmoothSwitchesAndContinuousAntiWindup) {
  Scenario s = load_scenario("paper-exp1", std::string("pd-smcv"));
  EXPECT_EQ(sensitivity_problem(s), "");
  s.controller.gains.switch_function = SwitchFunction::kSat;
  EXPECT_THAT(sensitivity_problem(s), ::testing::HasSubstr("switch: sat has kinks"));
  EXPECT_THROW(simulate_sensitivities(s, {{"k1", -1}}), InputError);
  s.simulation.sample_time_s = 0.1;
  s.controller.gains.switch_function = SwitchFunction::kSign;
  EXPECT_THAT(sensitivity_problem(s), ::testing::HasSubstr("switch: sign jumps"));
  // pd reads no switching function: its cost is smooth whatever `switch` says.
  s.controller.kind = *parse_cascade_name("pd");
  EXPECT_EQ(sensitivity_problem(s), "");
  Scenario aw =
      load_scenario(FORMTUNE_SOURCE_DIR "/scenarios/paper-exp1-saturated-anti-windup.yaml",
                    std::string("smc-smcv"));
  EXPECT_THAT(sensitivity_problem(aw), ::testing::HasSubstr("controller.anti_windup"));
  aw.simulation.sample_time_s = 0.05;
  EXPECT_EQ(sensitivity_problem(aw), "");
  EXPECT_THROW(simulate_sensitivities(load_scenario("paper-exp1", std::string("pd")), {{"kv", 0}}),
               InputError);
  EXPECT_THROW(simulate_sensitivities(load_scenario("paper-exp1", std::string("pd")), {{"kV", 2}}),
               InputError);
  // No gain at all: said so, in both modes (CVODES has no sensitivity system
  // of size 0; it once came out as "CVODES: out of memory").
  Scenario none = load_scenario("paper-exp1", std::string("pd"));
  for (const bool sampled : {false, true}) {
    if (sampled) none.simulation.sample_time_s = 0.1;
    EXPECT_THAT([&] { simulate_sensitivities(none, {}); },
                ::testing::ThrowsMessage<InputError>(
                    ::testing::StrEq("gradient: expected at least one gain to differentiate")));
  }
  // A gain the cascade does not read has derivative 0.
  Scenario pd = load_scenario("paper-exp1", std::string("pd"));
  pd.simulation.duration_s = 2.0;
  const MetricSensitivities m = simulate_sensitivities(pd, {{"kV", 0}, {"k1", -1}});
  ASSERT_TRUE(m.run.ok());
  EXPECT_EQ(m.ise.col(0).norm(), 0.0);
  EXPECT_NE(m.ise.col(1).norm(), 0.0);
}

}  // namespace
}  // namespace formtune
