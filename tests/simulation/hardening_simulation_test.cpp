// The closed loop under conditions that once gave wrong numbers with exit
// 0: a trace must not change the integration (bit-identical metrics, steps
// and failure time), a closed loop that blows up ends as "diverged", and
// sizes that would hang are refused up front.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>

#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune {
namespace {

using ::testing::HasSubstr;

bool same_bits(const Vec6& a, const Vec6& b) {
  for (int j = 0; j < 6; ++j)
    if (std::bit_cast<std::uint64_t>(a(j)) != std::bit_cast<std::uint64_t>(b(j))) return false;
  return true;
}

void expect_trace_invariant(const Scenario& s, SimulateOptions options, const char* what) {
  SCOPED_TRACE(what);
  const SimulationResult plain = simulate(s, options);
  for (double interval : {0.1, 0.0137, 1.0}) {
    options.record_trace = true;
    options.trace_interval_s = interval;
    const SimulationResult traced = simulate(s, options);
    EXPECT_EQ(traced.status, plain.status);
    EXPECT_EQ(traced.message, plain.message);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(traced.failure_time_s),
              std::bit_cast<std::uint64_t>(plain.failure_time_s));
    EXPECT_EQ(traced.steps, plain.steps);
    EXPECT_EQ(traced.rhs_evaluations, plain.rhs_evaluations);
    EXPECT_TRUE(same_bits(traced.metrics.ise, plain.metrics.ise)) << interval;
    EXPECT_TRUE(same_bits(traced.metrics.itae, plain.metrics.itae)) << interval;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(traced.metrics.effort),
              std::bit_cast<std::uint64_t>(plain.metrics.effort));
    ASSERT_FALSE(traced.trace.empty());
    // The rows are on the grid (and end at the last time reached).
    EXPECT_EQ(traced.trace.front().t_s, 0.0);
    if (plain.ok()) {
      EXPECT_EQ(traced.trace.back().t_s, s.simulation.duration_s);
      EXPECT_NEAR(traced.trace[1].t_s, interval, 1e-12);
    }
  }
}

TEST(TraceInvariance, ContinuousRunsAreBitIdenticalWithAndWithoutATrace) {
  // A success through a restart (the disturbance of paper-exp2)…
  expect_trace_invariant(load_scenario("paper-exp2"), {}, "paper-exp2");
  // …a failure by the step budget in the middle of the run…
  SimulateOptions budget;
  budget.max_steps = 400;
  const SimulationResult cut = simulate(load_scenario("paper-exp1"), budget);
  ASSERT_EQ(cut.status, SimulationStatus::kIntegratorFailure);
  ASSERT_GT(cut.failure_time_s, 0.5);  // in the middle of the run
  expect_trace_invariant(load_scenario("paper-exp1"), budget, "max_steps");
  // …and a divergence.
  Scenario tight = load_scenario("paper-exp1");
  tight.simulation.max_command = 1.0;
  ASSERT_EQ(simulate(tight).status, SimulationStatus::kDiverged);
  expect_trace_invariant(tight, {}, "diverged");
}

TEST(TraceInvariance, TraceRowsInterpolateTheSolution) {
  // At a row the state is the dense output there: compare with a run that
  // ends exactly at that time (a tolerance-level difference, rtol 1e-8).
  Scenario s = load_scenario("paper-exp1");
  SimulateOptions options;
  options.record_trace = true;
  options.trace_interval_s = 0.37;
  const SimulationResult traced = simulate(s, options);
  ASSERT_TRUE(traced.ok());
  const TraceSample& row = traced.trace[27];  // t = 9.99
  s.simulation.duration_s = row.t_s;
  const SimulationResult shorter = simulate(s);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 5; ++k)
      EXPECT_NEAR(row.robots[i](k), shorter.final_robots[i](k), 1e-5) << i << k;
}

TEST(Divergence, ABlownUpClosedLoopIsAFailureNotASuccess) {
  for (bool sampled : {false, true}) {
    Scenario s = load_scenario("paper-exp1");
    if (sampled) s.simulation.sample_time_s = 0.05;
    s.simulation.max_speed = 0.5;  // the robots reach about 1 m/s in paper-exp1
    const SimulationResult r = simulate(s);
    EXPECT_EQ(r.status, SimulationStatus::kDiverged) << sampled;
    EXPECT_THAT(r.message, HasSubstr("diverged at t = "));
    EXPECT_THAT(r.message, HasSubstr("> simulation.divergence.max_speed = 0.5"));
    EXPECT_GT(r.failure_time_s, 0.0);
    EXPECT_LT(r.failure_time_s, s.simulation.duration_s);
    EXPECT_STREQ(status_name(r.status), "diverged");
  }
}

TEST(Divergence, TheDefaultBoundsLeaveThePaperRunsAlone) {
  for (const char* preset : {"paper-exp1", "paper-exp2"})
    for (const char* c : {"pd", "pd-di", "pd-smcv", "smc", "smc-smcv", "smc-di"}) {
      const SimulationResult r = simulate(load_scenario(preset, std::string(c)));
      EXPECT_TRUE(r.ok()) << preset << " " << c << ": " << r.message;
    }
}

TEST(Divergence, BoundsAreReadAndChecked) {
  const std::string base(R"(robot: {a: 0.2, phi: [0.4, 0.3, 0, 1, 0, 1]}
reference: {center: [1, 1], radius: 10, rate: 0.01, d1: 2, d2: 2, beta: 1.0471975511965976}
initial: [{x: 10.5, y: 1.5, psi: 1.57}, {x: 9.5, y: 0, psi: 1.57}, {x: 11.5, y: -0.5, psi: 1.57}]
controller: {name: pd}
)");
  const Scenario s = parse_scenario(
      parse_yaml(base + "simulation: {duration: 5, divergence: {max_speed: 7, max_command: 9}}\n",
                 "d.yaml"),
      YamlReader("d.yaml"));
  EXPECT_EQ(s.simulation.max_speed, 7.0);
  EXPECT_EQ(s.simulation.max_command, 9.0);
  try {
    parse_scenario(
        parse_yaml(base + "simulation: {duration: 5, divergence: {max_speed: 0}}\n", "d.yaml"),
        YamlReader("d.yaml"));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("d.yaml: simulation.divergence.max_speed: expected a number > 0"));
  }
}

TEST(Bounds, SampleCountsAreCheckedBeforeAnyWork) {
  Scenario s = load_scenario("paper-exp1");
  s.simulation.sample_time_s = 1e-300;  // once an overflow: zero samples, every ISE 0
  EXPECT_THAT(s.validate(), HasSubstr("more than the limit of 1e+07"));
  EXPECT_THROW(simulate(s), InputError);
  s.simulation.sample_time_s = 0.05;
  s.simulation.duration_s = 1e9;
  EXPECT_THROW(simulate(s), InputError);
  Scenario c = load_scenario("paper-exp1");
  SimulateOptions options;
  options.record_trace = true;
  options.trace_interval_s = 1e-9;
  EXPECT_THAT(trace_size_problem(c, options), HasSubstr("more than the limit"));
  EXPECT_THROW(simulate(c, options), InputError);
  options.trace_interval_s = std::nan("");
  EXPECT_THROW(simulate(c, options), InputError);
}

}  // namespace
}  // namespace formtune
