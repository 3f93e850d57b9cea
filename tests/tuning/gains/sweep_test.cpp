// `formtune sweep`: the table holds the ISE of independent
// simulations, does not depend on the thread count, resumes from a cut
// history to the same table, and bad sweep files are refused with file + key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "formtune/formats/sweep_yaml.hpp"
#include "tests/tuning/gains/test_scenarios.hpp"
#include "formtune/tuning/gains/cost.hpp"
#include "formtune/tuning/gains/sweep.hpp"

namespace {

using formtune::testing::ProgramRun;
using formtune::testing::short_paper_yaml;
using formtune::testing::test_dir;
using formtune::testing::write_file;
using ::testing::HasSubstr;
constexpr auto read = &formtune::testing::read_text_file;
constexpr auto run = &formtune::testing::run_program;
namespace fs = std::filesystem;
namespace ft = formtune::tuning;

const char* kSweep =
    "scenario: s.yaml\n"
    "controllers: [pd, {controller: pd-smcv, gains: {kV: 2}}, smc-di]\n"
    "perturbation:\n"
    "  disturbance_factor: {from: 1, to: 20, points: 5, time: 1}\n";

TEST(SweepCli, TableIsTheIndependentSimulationsForAnyThreadCount) {
  const auto dir = test_dir("sweep_threads");
  write_file(dir / "s.yaml", short_paper_yaml(3.0, "pd"));
  write_file(dir / "w.yaml", kSweep);
  const std::string file = (dir / "w.yaml").string();
  const ProgramRun one =
      run(dir, "sweep '" + file + "' --threads 1 --csv '" + (dir / "1.csv").string() + "'");
  ASSERT_EQ(one.exit_status, 0) << one.err;
  EXPECT_THAT(one.out, HasSubstr("3 cascade(s) × 5 plant(s)"));
  const ProgramRun two =
      run(dir, "sweep '" + file + "' --threads 2 --json --csv '" + (dir / "2.csv").string() + "'");
  ASSERT_EQ(two.exit_status, 0) << two.err;
  EXPECT_EQ(read(dir / "1.csv"), read(dir / "2.csv"));
  const nlohmann::json j = nlohmann::json::parse(two.out);
  EXPECT_EQ(j["parameter"], "disturbance_factor");
  ASSERT_EQ(j["controllers"].size(), 3u);
  EXPECT_EQ(j["controllers"][1]["controller"], "pd-smcv");

  // Each cell is the simulation of the scenario with that cascade, those
  // gains and the disturbance factor k from t = 1 s on.
  const ft::SweepProblem p = formtune::load_sweep_file(file);
  ASSERT_EQ(p.points.size(), 5u);
  EXPECT_EQ(p.points[4].value, 20.0);
  for (std::size_t c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < 5; k += 2) {
      formtune::Scenario sc = formtune::load_scenario((dir / "s.yaml").string());
      sc.controller.kind = p.controllers[c].kind;
      sc.controller.gains = p.controllers[c].gains;
      sc.disturbance = formtune::Disturbance{1.0, formtune::Phi::Constant(p.points[k].value)};
      const formtune::SimulationResult r = formtune::simulate(sc);
      ASSERT_TRUE(r.ok());
      const nlohmann::json& row = j["controllers"][c]["rows"][k];
      EXPECT_EQ(row["ise"]["yc"].get<double>(), r.metrics.ise(4));
      EXPECT_EQ(row["ise_sum"].get<double>(), r.metrics.ise.sum());
    }
  EXPECT_EQ(p.controllers[1].gains.kV(0), 2.0);
}

TEST(SweepCli, ResumedFromACutHistoryGivesTheSameTable) {
  const auto dir = test_dir("sweep_resume");
  write_file(dir / "s.yaml", short_paper_yaml(3.0, "pd"));
  write_file(dir / "w.yaml", kSweep);
  const std::string file = (dir / "w.yaml").string();
  ASSERT_EQ(run(dir, "sweep '" + file + "' --csv '" + (dir / "full.csv").string() +
                         "' --history '" + (dir / "h.csv").string() + "'")
                .exit_status,
            0);
  const std::string history = read(dir / "h.csv");
  // Header, fingerprint, 6 rows and half of the 7th.
  std::size_t cut = 0;
  for (int i = 0; i < 9; ++i) cut = history.find('\n', cut) + 1;
  write_file(dir / "cut.csv", history.substr(0, cut + 20));
  const ProgramRun r = run(dir, "sweep '" + file + "' --csv '" + (dir / "resumed.csv").string() +
                                    "' --resume '" + (dir / "cut.csv").string() + "'");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(read(dir / "resumed.csv"), read(dir / "full.csv"));
  const std::string resumed_history = read(dir / "cut.csv");
  EXPECT_EQ(std::count(resumed_history.begin(), resumed_history.end(), '\n'), 2 + 15);

  // Another sweep's history is refused.
  write_file(dir / "w2.yaml",
             std::string(kSweep).replace(std::string(kSweep).find("points: 5"), 9, "points: 4"));
  const ProgramRun foreign = run(dir, "sweep '" + (dir / "w2.yaml").string() + "' --resume '" +
                                          (dir / "h.csv").string() + "'");
  EXPECT_EQ(foreign.exit_status, 2);
  EXPECT_THAT(foreign.err, HasSubstr("h.csv:2: the history belongs to another sweep"));
  write_file(dir / "bad.csv",
             history.substr(0, history.find('\n', history.find('\n') + 1) + 1) + "0,0,ok,x\n");
  const ProgramRun corrupt =
      run(dir, "sweep '" + file + "' --resume '" + (dir / "bad.csv").string() + "'");
  EXPECT_EQ(corrupt.exit_status, 2);
  EXPECT_THAT(corrupt.err, HasSubstr("bad.csv:3: corrupt sweep history"));
}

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

struct BadSweep {
  const char* name;
  const char* yaml;
  const char* message;
};
class BadSweepFile : public ::testing::TestWithParam<BadSweep> {};

TEST_P(BadSweepFile, IsRefusedWithFileAndKey) {
  const BadSweep& c = GetParam();
  const auto dir = test_dir(std::string("bad_sweep_") + c.name);
  write_file(dir / "s.yaml", short_paper_yaml(2.0, "pd"));
  write_file(dir / "w.yaml", c.yaml);
  const ProgramRun r = run(dir, "sweep '" + (dir / "w.yaml").string() + "'");
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("w.yaml: "));
  EXPECT_THAT(r.err, HasSubstr(c.message));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

#define SW_OK "scenario: s.yaml\ncontrollers: [pd]\n"
INSTANTIATE_TEST_SUITE_P(
    Messages, BadSweepFile,
    ::testing::Values(
        BadSweep{"unknown_key",
                 SW_OK "perturbation: {phi_spread: {spread: 0.1, samples: 2}}\nthread: 2\n",
                 "thread: unknown key"},
        BadSweep{"no_perturbation", SW_OK, "perturbation: required key is missing"},
        BadSweep{"both",
                 SW_OK "perturbation: {phi_spread: {spread: 0.1, samples: 2}, "
                       "disturbance_factor: {from: 1, to: 2, points: 2}}\n",
                 "perturbation: expected exactly one of disturbance_factor or phi_spread"},
        BadSweep{"bad_controller",
                 "scenario: s.yaml\ncontrollers: [pid]\n"
                 "perturbation: {phi_spread: {spread: 0.1, samples: 2}}\n",
                 "controllers[0]: expected one of pd"},
        BadSweep{"bad_gain",
                 "scenario: s.yaml\ncontrollers: [{controller: pd, gains: {k1: -1}}]\n"
                 "perturbation: {phi_spread: {spread: 0.1, samples: 2}}\n",
                 "controllers[0].gains.k1"},
        BadSweep{"bad_points",
                 SW_OK "perturbation: {disturbance_factor: {from: 1, to: 2, points: 0}}\n",
                 "perturbation.disturbance_factor.points: expected a whole number >= 1"},
        BadSweep{
            "late_time",
            SW_OK "perturbation: {disturbance_factor: {from: 1, to: 2, points: 2, time: 5}}\n",
            "perturbation.disturbance_factor.time: expected a disturbance time before the end"},
        BadSweep{"bad_spread", SW_OK "perturbation: {phi_spread: {spread: 1.5, samples: 2}}\n",
                 "perturbation.phi_spread.spread: expected a number in [0, 1)"},
        BadSweep{"missing_scenario",
                 "scenario: nope.yaml\ncontrollers: [pd]\n"
                 "perturbation: {phi_spread: {spread: 0.1, samples: 2}}\n",
                 "scenario: expected a scenario file"}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
