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
#include "fixtures/cli_prelude.hpp"
#include "fixtures/cli_checks.hpp"
#include "fixtures/test_files.hpp"
#include "fixtures/test_scenarios.hpp"
#include "formtune/models/number_text.hpp"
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

// Edited rows of a sweep history replayed by `formtune sweep --resume` are refused.
namespace {

namespace fs = std::filesystem;
using formtune::testing::joined;
using formtune::testing::lines_of;
using formtune::testing::ProgramRun;
using formtune::testing::run_command;
using formtune::testing::short_paper_yaml;
using formtune::testing::test_dir;
using formtune::testing::with_field;
using formtune::testing::write_file;
using ::testing::HasSubstr;
constexpr auto q = &formtune::testing::shell_word;

TEST(Replay, EditedSweepRowsAreRefused) {
  const auto dir = test_dir("harden_sweep");
  write_file(dir / "s.yaml", short_paper_yaml(2.0, "pd"));
  write_file(dir / "w.yaml",
             "scenario: s.yaml\ncontrollers: [pd]\nperturbation: {disturbance_factor: {from: 1, "
             "to: 3, points: 3, time: 1}}\n");
  ASSERT_EQ(run(dir, "sweep " + q(dir / "w.yaml") + " --history " + q(dir / "h.csv")).exit_status,
            0);
  const auto lines = lines_of(read(dir / "h.csv"));
  ASSERT_EQ(lines.size(), 5u);
  struct Case {
    std::string name;
    std::vector<std::string> lines;
    std::string expected;
  };
  auto edited = [&](std::size_t line, std::size_t field, const std::string& value) {
    auto l = lines;
    l[line] = with_field(l[line], field, value);
    return l;
  };
  // The d1 ISE of the first row (controller,point,status,d1,…).
  std::vector<std::string> first;
  std::stringstream in(lines[2]);
  for (std::string f; std::getline(in, f, ',');) first.push_back(f);
  const double ise = std::stod(first.at(3));
  const std::vector<Case> cases = {
      {"nan_cell", edited(3, 6, "nan"),
       ":4: corrupt sweep history: ISE 'nan' is not a finite number >= 0"},
      {"negative_cell", edited(4, 5, "-1"),
       ":5: corrupt sweep history: ISE '-1' is not a finite number >= 0"},
      {"changed_first", edited(2, 3, formtune::number_text(ise * 1.5)),
       ":3: simulation (controller 0, point"},
      {"failed_with_empty_message", edited(3, 2, "non_finite"),
       ":4: corrupt sweep history: the status and the message disagree"},
  };
  for (const Case& c : cases) {
    const fs::path h = dir / (c.name + ".csv");
    write_file(h, joined(c.lines));
    const ProgramRun r = run(dir, "sweep " + q(dir / "w.yaml") + " --resume " + q(h));
    EXPECT_EQ(r.exit_status, 2) << c.name << ": " << r.err << r.out;
    EXPECT_THAT(r.err, HasSubstr(c.expected)) << c.name;
    EXPECT_EQ(read(h), joined(c.lines)) << "a refused history is left alone";
  }
}

}  // namespace

// Figures without gnuplot: exit 1, the old files left alone.
namespace formtune {
namespace {

using namespace formtune::cli_test;  // fixtures/cli_prelude.hpp

TEST(MissingGnuplot, FiguresExitOneAndLeaveOldFiles) {
  const fs::path dir = fresh_dir("gnuplot");
  write_file(dir / "s.yaml", preset_with("  duration: 50", "  duration: 2"));
  write_file(
      dir / "w.yaml",
      "scenario: s.yaml\ncontrollers: [pd]\nperturbation: {disturbance_factor: {from: 1, to: 2, "
      "points: 2, time: 1}}\n");
  for (const char* ext : {".svg", ".png", ".dat", ".gp"})
    write_file(dir / (std::string("fig") + ext), "old\n");
  // The program by its absolute path, with a PATH that has no gnuplot.
  const auto r = run_command("env PATH=/nonexistent '" + std::string(FORMTUNE_PROGRAM) +
                                 "' sweep " + q(dir / "w.yaml") + " --figure " + q(dir / "fig"),
                             dir);
  EXPECT_EQ(r.exit_status, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("gnuplot is not on the PATH"));
  for (const char* ext : {".svg", ".png", ".dat", ".gp"})
    EXPECT_EQ(read_text(dir / (std::string("fig") + ext)), "old\n") << ext;
}

}  // namespace
}  // namespace formtune
