// The sweep's plants and grids (tuning/gains/sweep.hpp): the phi_spread
// samples are the tuning's samples for the same seed.
#include <gtest/gtest.h>

#include "formtune/tuning/gains/cost.hpp"
#include "formtune/tuning/gains/sweep.hpp"

namespace {

namespace ft = formtune::tuning;

TEST(Sweep, PhiSpreadSamplesAreTheTuningSamples) {
  ft::TuningProblem t;
  ft::WeightedScenario ws;
  t.scenarios.push_back(ws);
  t.robust = ft::RobustOptions{};
  t.robust->samples = 5;
  t.robust->phi_spread = 0.3;
  t.robust->seed = 7;
  const auto plants = ft::draw_plants(t).front();
  const auto sweep = ft::spread_plants(ws.scenario.robot.phi, 0.3, 5, 7);
  ASSERT_EQ(sweep.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(sweep[i], plants[i]);
  EXPECT_EQ(ft::linear_grid(1, 20, 20)[19], 20.0);
  EXPECT_EQ(ft::linear_grid(1, 20, 20)[1], 2.0);
}

}  // namespace
