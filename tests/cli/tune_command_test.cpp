// `formtune tune` through the program: bad tuning files are refused with
// their messages (exit 2), and a run's JSON reports gains whose re-simulated
// cost is the reported one.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fixtures/cli_prelude.hpp"
#include "fixtures/cli_checks.hpp"
#include "fixtures/test_files.hpp"
#include "fixtures/test_scenarios.hpp"

namespace {

using formtune::testing::ProgramRun;
using formtune::testing::short_paper_yaml;
using formtune::testing::test_dir;
using formtune::testing::write_file;
using ::testing::HasSubstr;
constexpr auto read = &formtune::testing::read_text_file;
constexpr auto run = &formtune::testing::run_program;

struct BadFile {
  const char* name;
  const char* yaml;
  const char* message;
};

class BadTuningFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadTuningFile, IsRefusedWithFileKeyAndExpectation) {
  const BadFile& c = GetParam();
  const auto dir = test_dir(std::string("bad_") + c.name);
  write_file(dir / "s.yaml", short_paper_yaml(2.0, "pd-smcv"));
  write_file(dir / "t.yaml", c.yaml);
  const ProgramRun r = run(dir, "tune '" + (dir / "t.yaml").string() + "'");
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("t.yaml: "));
  EXPECT_THAT(r.err, HasSubstr(c.message));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(r.out.empty());
}

#define TUNE_OK "scenarios: [s.yaml]\ncontroller: pd-smcv\n"
INSTANTIATE_TEST_SUITE_P(
    Messages, BadTuningFile,
    ::testing::Values(
        BadFile{"unknown_key", TUNE_OK "tune: {k1: {}}\nobjectiv: {}\n", "objectiv: unknown key"},
        BadFile{"no_scenarios", "controller: pd\ntune: {k1: {}}\n",
                "scenarios: required key is missing"},
        BadFile{"no_tune", TUNE_OK, "tune: required key is missing"},
        BadFile{"missing_scenario", "scenarios: [nope.yaml]\ncontroller: pd\ntune: {k1: {}}\n",
                "scenarios[0]: expected a scenario file"},
        BadFile{"bad_controller", "scenarios: [s.yaml]\ncontroller: pid\ntune: {k1: {}}\n",
                "controller: expected one of pd, pd-di, pd-smcv, smc, smc-smcv, smc-di, got 'pid'"},
        BadFile{"unused_gain", TUNE_OK "tune: {QD: {lower: 1, upper: 10}}\n",
                "tune.QD: pd-smcv has no gain QD"},
        BadFile{"unknown_gain", TUNE_OK "tune: {kp: {}}\n", "tune.kp: unknown gain"},
        BadFile{"switch", TUNE_OK "tune: {switch: {}}\n", "tune.switch: the switching function"},
        BadFile{"bounds_order", TUNE_OK "tune: {k1: {lower: 2, upper: 1}}\n",
                "tune.k1.upper: expected a number > lower (2), got 1"},
        BadFile{"log_nonpositive", TUNE_OK "tune: {k1: {lower: 0, upper: 1, scale: log}}\n",
                "tune.k1.lower: expected a number > 0 on a log scale, got 0"},
        BadFile{"bad_scale", TUNE_OK "tune: {k1: {scale: decibel}}\n",
                "tune.k1.scale: expected log or linear, got 'decibel'"},
        BadFile{"bound_length", TUNE_OK "tune: {kV: {lower: [1, 2, 3], per_component: true}}\n",
                "tune.kV.lower: expected a list of 2 numbers, got a list of 3"},
        BadFile{"unknown_algorithm",
                TUNE_OK "tune: {k1: {}}\noptimizer: {algorithm: [GN_DIRECT_L, LN_FOO]}\n",
                "optimizer.algorithm[1]: expected a derivative-free NLopt algorithm"},
        BadFile{"global_gradient_algorithm",
                TUNE_OK "tune: {k1: {}}\noptimizer: {algorithm: GD_STOGO}\n",
                "a global gradient-based algorithm"},
        BadFile{"gradient_of_a_max",
                TUNE_OK
                "tune: {k1: {}}\nobjective: {aggregate: max}\noptimizer: {algorithm: LD_SLSQP}\n",
                "optimizer.algorithm: LD_SLSQP needs the gradient of the cost, which is not "
                "defined here: "
                "objective.aggregate: max"},
        BadFile{"bad_budget", TUNE_OK "tune: {k1: {}}\noptimizer: {max_evaluations: 0}\n",
                "optimizer.max_evaluations: expected a whole number >= 1"},
        BadFile{"bad_threads", TUNE_OK "tune: {k1: {}}\noptimizer: {threads: 1.5}\n",
                "optimizer.threads: expected a whole number >= 1"},
        BadFile{"zero_multistart", TUNE_OK "tune: {k1: {}}\noptimizer: {multistart: 0}\n",
                "optimizer.multistart: expected a whole number >= 1"},
        BadFile{"huge_multistart", TUNE_OK "tune: {k1: {}}\noptimizer: {multistart: 101}\n",
                "optimizer.multistart: expected a whole number <= 100"},
        BadFile{"bad_spread", TUNE_OK "tune: {k1: {}}\nrobust: {phi_spread: 1.5}\n",
                "robust.phi_spread: expected a number in [0, 1)"},
        BadFile{"both_robust", TUNE_OK "tune: {k1: {}}\nrobust: {phi_spread: 0.1, from: r.yaml}\n",
                "robust.from: expected either phi_spread or from"},
        BadFile{"inflate_no_from",
                TUNE_OK "tune: {k1: {}}\nrobust: {phi_spread: 0.1, inflate: 9}\n",
                "robust.inflate: expected only with from"},
        BadFile{"bad_aggregate", TUNE_OK "tune: {k1: {}}\nobjective: {aggregate: mean}\n",
                "objective.aggregate: expected sum or max, got 'mean'"},
        BadFile{"negative_weight", TUNE_OK "tune: {k1: {}}\nobjective: {weights: {xc: -1}}\n",
                "objective.weights.xc: expected a number >= 0"},
        BadFile{"bad_weight_key", TUNE_OK "tune: {k1: {}}\nobjective: {weights: {x: 1}}\n",
                "objective.weights.x: unknown key"},
        BadFile{"zero_weight",
                "scenarios: [{scenario: s.yaml, weight: 0}]\ncontroller: pd\ntune: {k1: {}}\n",
                "scenarios[0].weight: expected a number > 0"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(TuneCli, JsonReportsGainsWhoseResimulatedCostIsTheFinalCost) {
  const auto dir = test_dir("cli_json");
  write_file(dir / "a.yaml", short_paper_yaml(4.0, "pd-smcv"));
  write_file(dir / "b.yaml", short_paper_yaml(3.0, "pd-smcv"));
  write_file(
      dir / "t.yaml",
      "scenarios: [a.yaml, {scenario: b.yaml, weight: 2}]\ncontroller: pd-smcv\n"
      "tune: {k1: {lower: 0.1, upper: 20}, kV: {lower: 0.05, upper: 10, per_component: true}}\n"
      "optimizer: {max_evaluations: 25, threads: 2}\n");
  const ProgramRun r = run(dir, "tune '" + (dir / "t.yaml").string() + "' --json --history '" +
                                    (dir / "h.csv").string() + "'");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["results"].size(), 1u);
  const auto& res = j["results"][0];
  for (const char* key : {"controller", "gains", "cost", "ise", "evaluations", "failed_evaluations",
                          "status", "history"})
    EXPECT_TRUE(res.contains(key)) << key;
  EXPECT_EQ(res["controller"], "pd-smcv");
  EXPECT_EQ(res["status"], "ok");
  EXPECT_LE(res["evaluations"].get<int>(), 25);
  EXPECT_LE(res["cost"]["final"].get<double>(), res["cost"]["initial"].get<double>());
  EXPECT_EQ(j["ranking"], nlohmann::json::array({"pd-smcv"}));
  EXPECT_TRUE(res["gains"]["k1"].is_number());
  ASSERT_EQ(res["gains"]["kV"].size(), 2u);

  // Paste the gains into the scenarios and simulate them independently.
  double resimulated = 0.0;
  for (const auto& [file, weight] : {std::pair{"a.yaml", 1.0}, std::pair{"b.yaml", 2.0}}) {
    std::string text = read(dir / file);
    text.replace(text.find("controller:"), std::string::npos,
                 "controller:\n  name: pd-smcv\n  gains: {k1: " + res["gains"]["k1"].dump() +
                     ", kV: " + res["gains"]["kV"].dump() + "}\n");
    write_file(dir / (std::string("tuned_") + file), text);
    const ProgramRun s =
        run(dir, "simulate '" + (dir / (std::string("tuned_") + file)).string() + "' --json");
    ASSERT_EQ(s.exit_status, 0) << s.err;
    const auto sj = nlohmann::json::parse(s.out);
    double sum = 0.0;
    for (const auto& [k, v] : sj["ise"].items()) sum += v.get<double>();
    resimulated += weight * sum;
    EXPECT_NEAR(res["ise"][file]["xc"].get<double>(), sj["ise"]["xc"].get<double>(),
                1e-5 * sj["ise"]["xc"].get<double>());
  }
  const double final_cost = res["cost"]["final"].get<double>();
  EXPECT_NEAR(final_cost, resimulated, 1e-5 * resimulated);

  // The history: a header and one row per evaluation.
  const std::string history = read(dir / "h.csv");
  EXPECT_THAT(history, HasSubstr("controller,evaluation,stage,algorithm,k1,kV_u,kV_w,cost,ok"));
  EXPECT_EQ(std::count(history.begin(), history.end(), '\n'),
            2 + res["evaluations"].get<int>());  // + the fingerprint
}

TEST(TuneCli, TableReportHasStagesGainsBlockAndRanking) {
  const auto dir = test_dir("cli_table");
  write_file(dir / "a.yaml", short_paper_yaml(3.0, "pd"));
  write_file(dir / "t.yaml",
             "scenarios: [a.yaml]\ncontroller: [pd, pd-di]\n"
             "tune: {k1: {lower: 0.1, upper: 20}, QD: {lower: 1, upper: 50}}\n"
             "optimizer: {algorithm: [LN_BOBYQA], max_evaluations: 12}\n");
  const ProgramRun r = run(dir, "tune '" + (dir / "t.yaml").string() + "'");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("LN_BOBYQA"));
  EXPECT_THAT(r.out, HasSubstr("tuned gains (paste under controller.gains"));
  EXPECT_THAT(r.out, HasSubstr("    k1: "));
  EXPECT_THAT(r.out, HasSubstr("    QD: "));
  EXPECT_THAT(r.out, HasSubstr("ranking by tuned cost"));
  // The default history file sits next to the tuning file.
  EXPECT_TRUE(std::filesystem::exists(dir / "t.history.csv"));
  EXPECT_TRUE(r.err.empty()) << r.err;  // no progress line when stderr is not a terminal
}

}  // namespace

// Histories under faults (formats/history.hpp) through `formtune tune`: Ctrl-C
// in the first evaluation, a resume interrupted by SIGINT or SIGKILL before
// anything new (the old history stays byte for byte), two processes on one
// history (the second is refused), an output that is an input, an edited
// row replayed by tune --resume (refused).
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

std::string program() { return std::string("'") + FORMTUNE_PROGRAM + "'"; }

/// Runs `formtune ARGS` in the background and sends `signal` after `delay_s`.
ProgramRun run_and_signal(const fs::path& dir, const std::string& args, const char* signal,
                          double delay_s) {
  return run_command(program() + " " + args + " & p=$!; sleep " + std::to_string(delay_s) +
                         "; kill -" + signal + " $p; wait $p",
                     dir);
}

/// Files a run may leave behind by mistake: temporaries and held locks.
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos)
      out.push_back(e.path().filename());
  return out;
}

/// Each evaluation simulates 3 s of paper-exp1 on 1000 plants: about 1.2 s
/// on two threads of a 2-core machine (measured), so that a signal sent
/// 0.5 s after the start lands inside the first evaluation even on a
/// machine twice as fast (200 plants stopped being enough when the
/// continuous engine got 2.4x faster).
std::string slow_tuning(int evaluations) {
  return "scenarios: [s.yaml]\ncontroller: pd-smcv\ntune: {k1: {lower: 0.1, upper: 20}}\n"
         "robust: {samples: 1000, phi_spread: 0.2, seed: 1}\n"
         "optimizer: {max_evaluations: " +
         std::to_string(evaluations) + ", threads: 2}\n";
}

TEST(Interrupted, CtrlCInTheFirstEvaluationReportsAndExits130) {
  const auto dir = test_dir("harden_first");
  write_file(dir / "s.yaml", short_paper_yaml(3.0, "pd-smcv"));
  write_file(dir / "t.yaml", slow_tuning(5));
  for (const char* json : {"", " --json"}) {
    const ProgramRun r = run_and_signal(
        dir, "tune " + q(dir / "t.yaml") + json + " --history " + q(dir / "h.csv"), "INT", 0.5);
    ASSERT_EQ(r.exit_status, 130) << json << r.err;  // 139 was the crash
    if (*json) {
      const auto j = nlohmann::json::parse(r.out);
      EXPECT_EQ(j["results"][0]["status"], "interrupted");
      EXPECT_TRUE(j["results"][0]["cost"]["initial"].is_null());
    } else {
      EXPECT_THAT(r.out, HasSubstr("interrupted"));
    }
    EXPECT_FALSE(fs::exists(dir / "h.csv")) << "nothing was evaluated: no history";
    EXPECT_THAT(temporaries(dir), ::testing::IsEmpty());
  }
}

TEST(Interrupted, AResumeStoppedBeforeANewRowLeavesTheHistoryByteForByte) {
  const auto dir = test_dir("harden_resume");
  write_file(dir / "s.yaml", short_paper_yaml(3.0, "pd-smcv"));
  write_file(dir / "t.yaml", slow_tuning(3));
  ASSERT_EQ(run(dir, "tune " + q(dir / "t.yaml") + " --history " + q(dir / "full.csv")).exit_status,
            0);
  const std::string full = read(dir / "full.csv");
  // Header, fingerprint and two rows: the resume re-simulates evaluation 0
  // (seconds), during which it is stopped.
  std::size_t cut = 0;
  for (int i = 0; i < 4; ++i) cut = full.find('\n', cut) + 1;
  const std::string part = full.substr(0, cut);
  for (const char* signal : {"INT", "KILL"}) {
    write_file(dir / "h.csv", part);
    const ProgramRun r = run_and_signal(
        dir, "tune " + q(dir / "t.yaml") + " --resume " + q(dir / "h.csv"), signal, 0.5);
    EXPECT_EQ(r.exit_status, std::string(signal) == "INT" ? 130 : 128 + 9) << r.err;
    EXPECT_EQ(read(dir / "h.csv"), part) << signal << ": the old history must be whole";
  }
  // The lock of the killed process is not held: the history resumes.
  const ProgramRun again = run(dir, "tune " + q(dir / "t.yaml") + " --resume " + q(dir / "h.csv"));
  EXPECT_EQ(again.exit_status, 0) << again.err;
  const std::string resumed = read(dir / "h.csv");
  EXPECT_EQ(std::count(resumed.begin(), resumed.end(), '\n'),
            std::count(full.begin(), full.end(), '\n'));
}

TEST(Lock, ASecondProcessOnTheSameHistoryIsRefused) {
  const auto dir = test_dir("harden_lock");
  write_file(dir / "s.yaml", short_paper_yaml(3.0, "pd-smcv"));
  write_file(dir / "t.yaml", slow_tuning(5));
  const ProgramRun r = run_command(program() + " tune " + q(dir / "t.yaml") + " --history " +
                                       q(dir / "h.csv") + " >/dev/null 2>&1 & p=$!; sleep 0.5; " +
                                       program() + " tune " + q(dir / "t.yaml") + " --history " +
                                       q(dir / "h.csv") + "; s=$?; kill -INT $p; wait $p; exit $s",
                                   dir);
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_THAT(r.err, HasSubstr("h.csv: in use by another formtune process"));
  EXPECT_FALSE(fs::exists(dir / "h.csv.lock")) << "released at exit";
  // Once the first run's history is on disk, a second is still refused as
  // "in use", not as a history that exists (which --overwrite would not fix).
  fs::remove(dir / "h.csv");
  const ProgramRun published =
      run_command(program() + " tune " + q(dir / "t.yaml") + " --history " + q(dir / "h.csv") +
                      " >/dev/null 2>&1 & p=$!; for i in $(seq 400); do [ -e " + q(dir / "h.csv") +
                      " ] && break; sleep 0.05; done; " + program() + " tune " + q(dir / "t.yaml") +
                      " --history " + q(dir / "h.csv") + "; s=$?; kill -INT $p; wait $p; exit $s",
                  dir);
  EXPECT_EQ(published.exit_status, 2);
  EXPECT_THAT(published.err, HasSubstr("h.csv: in use by another formtune process"));
  EXPECT_FALSE(fs::exists(dir / "h.csv.lock")) << "released at exit";
}

TEST(Outputs, AHistoryThatIsTheTuningFileIsRefused) {
  const auto dir = test_dir("harden_same");
  write_file(dir / "s.yaml", short_paper_yaml(1.0, "pd"));
  write_file(dir / "t.yaml",
             "scenarios: [s.yaml]\ncontroller: pd\ntune: {k1: {lower: 0.1, upper: 20}}\n");
  const std::string before = read(dir / "t.yaml");
  const ProgramRun r = run(dir, "tune " + q(dir / "t.yaml") + " --history " + q(dir / "t.yaml"));
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_THAT(r.err, HasSubstr("would overwrite the tuning file"));
  EXPECT_EQ(read(dir / "t.yaml"), before);
}

TEST(Replay, ATuneRowWithANonFiniteCostIsRefused) {
  const auto dir = test_dir("harden_tune_nan");
  write_file(dir / "s.yaml", short_paper_yaml(1.0, "pd"));
  write_file(dir / "t.yaml",
             "scenarios: [s.yaml]\ncontroller: pd\ntune: {k1: {lower: 0.1, upper: 20}}\n"
             "optimizer: {max_evaluations: 6}\n");
  ASSERT_EQ(run(dir, "tune " + q(dir / "t.yaml") + " --history " + q(dir / "h.csv")).exit_status,
            0);
  auto lines = lines_of(read(dir / "h.csv"));
  lines[4] = with_field(lines[4], 5, "nan");  // controller,evaluation,stage,algorithm,k1,cost
  write_file(dir / "bad.csv", joined(lines));
  const ProgramRun r = run(dir, "tune " + q(dir / "t.yaml") + " --resume " + q(dir / "bad.csv"));
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_THAT(r.err,
              HasSubstr("bad.csv:5: corrupt history: cost: 'nan' is not a finite number >= 0"));
}

// A rerun replaced the history of the earlier run (254 rows became 21, and
// the earlier run could no longer be resumed): an existing history is now
// refused, exit 2 and one line, unless the run continues it (--resume of
// that file) or --overwrite says to replace it.
TEST(Outputs, AnExistingHistoryIsRefusedUnlessResumedOrOverwritten) {
  const auto dir = test_dir("harden_existing");
  write_file(dir / "s.yaml", short_paper_yaml(1.0, "pd"));
  write_file(dir / "t.yaml",
             "scenarios: [s.yaml]\ncontroller: pd\ntune: {k1: {lower: 0.1, upper: 20}}\n"
             "optimizer: {max_evaluations: 4, threads: 1}\n");
  const fs::path history = dir / "t.history.csv";  // the default, beside the tuning file
  const std::string tune = "tune " + q(dir / "t.yaml");
  ASSERT_EQ(run(dir, tune).exit_status, 0);
  const std::string first = read(history);
  ASSERT_EQ(std::count(first.begin(), first.end(), '\n'), 2 + 4) << first;
  auto expect_refused = [&](const std::string& args, const fs::path& kept,
                            const std::string& before) {
    const ProgramRun r = run(dir, args);
    EXPECT_EQ(r.exit_status, 2) << args << "\n" << r.err;
    EXPECT_EQ(r.err, "formtune: " + kept.string() + ": the history exists; pass --resume " +
                         kept.string() + " to continue it or --overwrite to replace it\n")
        << args;
    EXPECT_TRUE(r.out.empty()) << args;
    EXPECT_EQ(read(kept), before) << args << ": the history must be left as it was";
    EXPECT_FALSE(fs::exists(dir / "c.yaml")) << args << ": nothing else is written";
  };
  // The plain rerun, the default history.
  expect_refused(tune, history, first);
  expect_refused(tune + " --out " + q(dir / "c.yaml"), history, first);
  // --history naming any existing file.
  write_file(dir / "notes.csv", "kept\n");
  expect_refused(tune + " --history " + q(dir / "notes.csv"), dir / "notes.csv", "kept\n");
  // Resumed into another file that exists: --resume continues the resumed file only.
  write_file(dir / "old.csv", first);
  expect_refused(tune + " --resume " + q(dir / "old.csv") + " --history " + q(history), history,
                 first);

  // --resume of the history itself continues it (every row replayed, none new).
  ProgramRun r = run(dir, tune + " --resume " + q(history));
  EXPECT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(read(history), first);
  // --overwrite replaces it: with the default path, --history and a resume into it.
  r = run(dir, tune + " --history " + q(dir / "notes.csv") + " --overwrite");
  EXPECT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(lines_of(read(dir / "notes.csv")).size(), 2u + 4u);
  EXPECT_EQ(lines_of(read(dir / "notes.csv")).front(), lines_of(first).front());
  write_file(history, "kept\n");
  r = run(dir, tune + " --overwrite");
  EXPECT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(lines_of(read(history)).size(), 2u + 4u);
  write_file(history, "kept\n");
  r = run(dir,
          tune + " --resume " + q(dir / "old.csv") + " --history " + q(history) + " --overwrite");
  EXPECT_EQ(r.exit_status, 0) << r.err;
  // The replayed rows, nothing new (evaluation 0 is re-simulated: its seconds differ).
  auto without_seconds = [](std::vector<std::string> lines) {
    for (std::size_t i = 2; i < lines.size(); ++i) lines[i] = with_field(lines[i], 8, "");
    return lines;
  };
  EXPECT_EQ(without_seconds(lines_of(read(history))), without_seconds(lines_of(first)));
  // A history that does not exist needs neither.
  r = run(dir, tune + " --history " + q(dir / "new.csv"));
  EXPECT_EQ(r.exit_status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "new.csv"));
}

}  // namespace

// Tuning files' whole numbers and seeds, and the table's labels.
namespace formtune {
namespace {

using namespace formtune::cli_test;  // fixtures/cli_prelude.hpp

TEST(TuningFile, WholeNumbersSayTheirLimitAndSeedsAreExact) {
  const fs::path dir = fresh_dir("tunefile");
  write_file(dir / "s.yaml", preset_with("  duration: 50", "  duration: 1"));
  const std::string quick = "optimizer: {max_evaluations: 2, threads: 1}\n";
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"optimizer: {max_evaluations: 1000000000000}\n",
       "optimizer.max_evaluations: expected a whole number <= 2147483647, got '1000000000000'"},
      {"robust: {samples: 1, seed: 18446744073709551616}\n" + quick,
       "robust.seed: expected a whole number in [0, 18446744073709551615], got "
       "'18446744073709551616'"},
      {"robust: {samples: 1, seed: -1}\n" + quick,
       "robust.seed: expected a whole number in [0, 18446744073709551615]"},
  };
  for (const auto& [tail, expected] : refused) {
    write_file(dir / "t.yaml", kTuneHead + tail);
    const std::string args = "tune " + q(dir / "t.yaml") + " --history " + q(dir / "h.csv");
    expect_refused(run_formtune(args, dir), tail, expected);
  }
  for (const char* seed : {"18446744073709551615", "9007199254740993"}) {
    write_file(dir / "t.yaml",
               kTuneHead + std::string("robust: {samples: 1, seed: ") + seed + "}\n" + quick);
    const auto r = run_formtune(
        "tune " + q(dir / "t.yaml") + " --history " + q(dir / "h.csv") + " --overwrite", dir);
    EXPECT_EQ(r.exit_status, 0) << seed << "\n" << r.err;
  }
}

TEST(Tune, WeightedLabelsKeepTheColumnsApart) {
  const fs::path dir = fresh_dir("labels");
  write_file(dir / "s.yaml", preset_with("  duration: 50", "  duration: 1"));
  write_file(dir / "t.yaml",
             "scenarios: [{scenario: s.yaml, weight: 2}, {scenario: s.yaml, weight: 1e308},\n"
             "  {scenario: s.yaml, name: a-label-much-longer-than-forty-characters-in-all}]\n"
             "controller: pd\ntune: {k1: {lower: 0.1, upper: 20}}\noptimizer: {max_evaluations: 2, "
             "threads: 1}\n");
  const auto r = run_formtune("tune " + q(dir / "t.yaml") + " --history " + q(dir / "h.csv"), dir);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("s.yaml x2  "));
  EXPECT_THAT(r.out, HasSubstr("s.yaml#2 x1.000e+308  "));
  EXPECT_THAT(r.out, HasSubstr("a-label-much-longer-than-forty-charac...  "));
  // Every row of the table has its cells where the header has its names.
  std::istringstream lines(r.out);
  std::string line;
  std::size_t initial_column = std::string::npos;
  while (std::getline(lines, line)) {
    if (line.rfind("scenario ", 0) == 0) initial_column = line.find("gains");
    if (line.find(" initial ") != std::string::npos && line.rfind("total", 0) != 0 &&
        initial_column != std::string::npos) {
      EXPECT_EQ(line.find("initial"), initial_column) << line;
    }
  }
  EXPECT_NE(initial_column, std::string::npos) << r.out;
}

}  // namespace
}  // namespace formtune
