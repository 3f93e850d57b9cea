// The program end to end (docs/formats.md §8): exit statuses, messages, JSON
// shapes; and under faults across its commands: a full disk, outputs that are
// inputs or each other, bounded sizes, failures that say which cascade failed.
// Never a signal, never exit 0 with a truncated file, and every pre-existing
// file replaced whole or left untouched.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "fixtures/cli_prelude.hpp"
#include "cli_helpers.hpp"
#include "fixtures/cli_checks.hpp"
#include "fixtures/report_checks.hpp"
#include "fixtures/test_files.hpp"
#include "fixtures/test_scenarios.hpp"
#include "formtune/models/presets.hpp"

namespace formtune {
namespace {

using ::testing::HasSubstr;
using testing::run_formtune;
using testing::write_temp_file;

using testing::preset_with;

TEST(CliTest, SimulateJsonHasTheSpecKeys) {
  const auto r = run_formtune("simulate paper-exp1 --controller pd --json");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["controller"], "pd");
  EXPECT_EQ(j["mode"], "continuous");
  for (const char* key : {"ise", "iae", "itae"})
    for (const char* v : {"d1", "d2", "beta", "xc", "yc", "theta"})
      EXPECT_TRUE(j[key][v].is_number()) << key << v;
  EXPECT_TRUE(j["effort"].is_number());
  EXPECT_DOUBLE_EQ(j["final"]["t"].get<double>(), 50.0);
  EXPECT_EQ(j["final"]["q"].size(), 6u);
  EXPECT_EQ(j["final"]["robots"].size(), 3u);
  EXPECT_EQ(j["final"]["robots"][0].size(), 5u);
  EXPECT_GT(j["solver"]["steps"].get<long>(), 0);
  EXPECT_GT(j["solver"]["rhs_evaluations"].get<long>(), 0);
}

TEST(CliTest, SimulateTableAndTrace) {
  const auto trace = write_temp_file("trace.csv", "");
  const auto r =
      run_formtune("simulate paper-exp1 --trace '" + trace.string() + "' --trace-interval 1");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("ISE"));
  EXPECT_THAT(r.out, HasSubstr("pd-smcv, continuous mode"));
  const std::string csv = testing::read_text(trace);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 52);  // header + t = 0..50
  EXPECT_THAT(csv, ::testing::StartsWith("t,d1,d2,beta,xc,yc,theta,d1_d,"));
}

TEST(CliTest, ReproduceJsonHasAllTwelveRuns) {
  const auto r = run_formtune("reproduce --json");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* e : {"paper-exp1", "paper-exp2"})
    for (const char* c : {"pd", "pd-di", "pd-smcv", "smc", "smc-smcv", "smc-di"})
      EXPECT_TRUE(j["experiments"][e][c]["ise"]["xc"].is_number()) << e << " " << c;
}

TEST(CliTest, BadInputExitsTwoWithOneLine) {
  struct Case {
    std::string args, expected;
  };
  const auto bad_gain =
      write_temp_file("bad-gain.yaml", preset_with("    kV: 1.5", "    kV: [1, 2, 3]"));
  const auto bad_yaml = write_temp_file("bad-syntax.yaml", "robot: [1, 2\n");
  const std::vector<Case> cases = {
      {"simulate '" + bad_gain.string() + "'",
       bad_gain.string() +
           ": controller.gains.kV: expected a number or a list of 2 numbers, got a list of 3"},
      {"simulate '" + bad_yaml.string() + "'", "not valid YAML"},
      {"simulate does-not-exist.yaml", "no such file, and not a preset"},
      {"simulate paper-exp1 --controller pid", "--controller: expected one of"},
      {"simulate", "SCENARIO is required"},
      {"frobnicate", "frobnicate"},
  };
  for (const auto& c : cases) {
    const auto r = run_formtune(c.args);
    EXPECT_EQ(r.exit_status, 2) << c.args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.expected)) << c.args;
    EXPECT_EQ(r.out, "") << c.args;
  }
}

TEST(CliTest, CollinearStartExitsOneWithTimeAndReason) {
  std::string text = preset_with("  - {x: 10.5, y: 1.5,", "  - {x: 10.5, y: 0.5,");
  text.replace(text.find("  - {x: 9.5, y: 0.0,"), 20, "  - {x: 9.5, y: 0.5,");
  text.replace(text.find("  - {x: 11.5, y: -0.5,"), 22, "  - {x: 11.5, y: 0.5,");
  const auto file = write_temp_file("collinear.yaml", text);
  const auto r = run_formtune("simulate '" + file.string() + "'");
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_THAT(r.err, HasSubstr("t = 0 s: degenerate formation: collinear robots"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
}

TEST(CliTest, HelpExitsZero) {
  const auto r = run_formtune("--help");
  EXPECT_EQ(r.exit_status, 0);
  EXPECT_THAT(r.out, HasSubstr("simulate"));
}

}  // namespace
}  // namespace formtune

namespace formtune {
namespace {

using namespace formtune::cli_test;  // fixtures/cli_prelude.hpp

/// A 64 kB tmpfs, filled but for `free_kb`: needs root (CI runs as root).
class FullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh_dir("disk");
    mnt_ = dir_ / "mnt";
    fs::create_directories(mnt_);
    if (::geteuid() != 0 || ::mount("tmpfs", mnt_.c_str(), "tmpfs", 0, "size=64k") != 0)
      GTEST_SKIP() << "mounting a small tmpfs needs root (CI runs as root); the injectable writer "
                      "of io_test covers the same paths";
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount(mnt_.c_str());
  }
  /// Fills the file system but for about `free_kb`.
  void fill(int free_kb) {
    run_command("dd if=/dev/zero of=" + q(mnt_ / "fill") +
                " bs=1k count=" + std::to_string(64 - free_kb));
  }
  fs::path dir_, mnt_;
  bool mounted_ = false;
};

TEST_F(FullDisk, EveryWriterExitsOneNamingTheFileAndKeepsOldFiles) {
  write_file(mnt_ / "trace.csv", "old trace\n");
  write_file(mnt_ / "log.csv", "old log\n");
  write_file(dir_ / "s.yaml", preset_with("  duration: 50", "  duration: 20"));
  fill(4);
  struct Case {
    std::string args;
    fs::path file;
    std::string old;  ///< empty: no file before
  };
  const std::vector<Case> cases = {
      {"simulate " + q(dir_ / "s.yaml") + " --trace " + q(mnt_ / "trace.csv") +
           " --trace-interval 0.01",
       mnt_ / "trace.csv", "old trace\n"},
      {"excite --duration 200 --out " + q(mnt_ / "log.csv"), mnt_ / "log.csv", "old log\n"},
      {"reproduce --out " + q(mnt_ / "report"), mnt_ / "report" / "tables.md", ""},
  };
  for (const Case& c : cases) {
    const auto r = run_formtune(c.args, dir_);
    EXPECT_EQ(r.exit_status, 1) << c.args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr("No space left on device")) << c.args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    if (c.old.empty())
      EXPECT_FALSE(fs::exists(c.file) && fs::file_size(c.file) > 0 && read_text(c.file).empty())
          << c.args;
    else
      EXPECT_EQ(read_text(c.file), c.old) << c.args << ": the old file must be untouched";
  }
  // No temporaries left behind on the full disk.
  for (const auto& e : fs::recursive_directory_iterator(mnt_))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST_F(FullDisk, TuneAndSweepHistoriesStayWhole) {
  write_file(dir_ / "s.yaml", preset_with("  duration: 50", "  duration: 3"));
  write_file(dir_ / "t.yaml",
             "scenarios: [s.yaml]\ncontroller: pd\ntune: {k1: {lower: 0.1, upper: 20}}\n"
             "optimizer: {max_evaluations: 12, threads: 2}\n");
  // A complete history on the roomy disk, then 4 of its rows on the full one.
  ASSERT_EQ(run_formtune("tune " + q(dir_ / "t.yaml") + " --history " + q(dir_ / "full.csv"), dir_)
                .exit_status,
            0);
  const std::string full = read_text(dir_ / "full.csv");
  std::size_t cut = 0;
  for (int i = 0; i < 6; ++i) cut = full.find('\n', cut) + 1;
  const std::string part = full.substr(0, cut);
  write_file(mnt_ / "h.csv", part);
  write_file(mnt_ / "w.csv", "old table\n");
  fill(1);
  // Resuming must simulate new evaluations: their rows cannot be written.
  const auto r =
      run_formtune("tune " + q(dir_ / "t.yaml") + " --resume " + q(mnt_ / "h.csv"), dir_);
  EXPECT_EQ(r.exit_status, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr(q(mnt_ / "h.csv").substr(1, (mnt_ / "h.csv").string().size())));
  EXPECT_EQ(read_text(mnt_ / "h.csv"), part) << "the resumed history was replaced";
  // A fresh history on the full disk: exit 1, not a success with an empty file.
  const auto fresh =
      run_formtune("tune " + q(dir_ / "t.yaml") + " --history " + q(mnt_ / "new.csv"), dir_);
  EXPECT_EQ(fresh.exit_status, 1) << fresh.err;
  EXPECT_FALSE(fs::exists(mnt_ / "new.csv") &&
               read_text(mnt_ / "new.csv").find("\n") == std::string::npos);
  // A sweep table.
  write_file(
      dir_ / "w.yaml",
      "scenario: s.yaml\ncontrollers: [pd]\nperturbation: {disturbance_factor: {from: 1, to: 3, "
      "points: 3, time: 1}}\n");
  const auto sweep = run_formtune("sweep " + q(dir_ / "w.yaml") + " --csv " + q(mnt_ / "w.csv") +
                                      " --history " + q(dir_ / "wh.csv"),
                                  dir_);
  EXPECT_EQ(sweep.exit_status, 1) << sweep.err;
  EXPECT_EQ(read_text(mnt_ / "w.csv"), "old table\n");
}

TEST(Outputs, NoOutputMayBeAFileReadOrAnotherOutput) {
  const fs::path dir = fresh_dir("roles");
  write_file(dir / "s.yaml", preset_with("  duration: 50", "  duration: 2"));
  write_file(dir / "robot.yaml", "phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]\n");
  std::string s2 = preset_with("  duration: 50", "  duration: 2");
  const auto phi = s2.find("  phi: [");
  ASSERT_NE(phi, std::string::npos);
  s2.replace(phi, s2.find('\n', phi) - phi, "  phi: {from: robot.yaml}");
  write_file(dir / "s2.yaml", s2);
  write_file(
      dir / "t.yaml",
      "scenarios: [s.yaml, {scenario: s2.yaml, weight: 2}]\ncontroller: pd\ntune: {k1: {lower: "
      "0.1, upper: 20}}\n"
      "optimizer: {max_evaluations: 3, threads: 1}\n");
  write_file(dir / "w.yaml",
             "scenario: s2.yaml\ncontrollers: [pd]\n"
             "perturbation: {disturbance_factor: {from: 1, to: 2, points: 2, time: 1}}\n");
  write_file(dir / "cmd.csv", "t,u_ref,w_ref\n0,0.1,0\n1,0.2,0.1\n2,0.1,0\n");
  ASSERT_EQ(run_formtune("excite --duration 20 --out " + q(dir / "run1.csv") + " --poses-out " +
                             q(dir / "p.csv"),
                         dir)
                .exit_status,
            0);
  fs::copy_file(dir / "run1.csv", dir / "run2.csv");
  struct Case {
    std::string args;
    fs::path file;  ///< must stay as it was
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"tune t.yaml --out s.yaml", "s.yaml", "controller file would overwrite"},
      {"tune t.yaml --out s2.yaml", "s2.yaml", "controller file would overwrite"},
      {"tune t.yaml --history s2.yaml", "s2.yaml", "history would overwrite"},
      {"tune t.yaml --report s.yaml", "s.yaml", "report directory would overwrite"},
      {"tune t.yaml --out robot.yaml", "robot.yaml", "controller file would overwrite"},
      {"tune t.yaml --out h.csv --history h.csv", "t.yaml",
       "controller file and the history would be one file"},
      {"sweep w.yaml --csv s2.yaml", "s2.yaml", "sweep table would overwrite"},
      {"sweep w.yaml --history robot.yaml", "robot.yaml", "history would overwrite"},
      {"simulate s2.yaml --trace robot.yaml", "robot.yaml", "trace file would overwrite"},
      {"identify run1.csv --out run1.csv", "run1.csv", "robot file would overwrite the log"},
      {"identify run1.csv --validate run2.csv --out ./run2.csv", "run2.csv",
       "would overwrite the validation log"},
      {"excite --replay cmd.csv --out cmd.csv", "cmd.csv",
       "identification log would overwrite the command file"},
      {"excite --replay cmd.csv --poses-out cmd.csv", "cmd.csv",
       "pose log would overwrite the command file"},
      {"excite --scenario s2.yaml --poses-out robot.yaml", "robot.yaml",
       "pose log would overwrite the input file"},
      {"excite --out x.csv --poses-out ./x.csv", "x.csv",
       "pose log and the identification log would be one file"},
      {"log from-poses p.csv --commands cmd.csv --out p.csv", "p.csv",
       "would overwrite the pose log"},
      {"log from-poses p.csv --commands cmd.csv --out cmd.csv", "cmd.csv",
       "would overwrite the command log"},
  };
  for (const Case& c : cases) {
    const bool existed = fs::exists(dir / c.file);
    const std::string before = existed ? read_text(dir / c.file) : "";
    const auto r =
        run_command("cd " + q(dir) + " && " + q(FORMTUNE_PROGRAM) + " " + c.args, dir / "run");
    EXPECT_EQ(r.exit_status, 2) << c.args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.expected)) << c.args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(fs::exists(dir / c.file), existed) << c.args;
    if (existed) {
      EXPECT_EQ(read_text(dir / c.file), before) << c.args << ": an input was changed";
    }
  }
  EXPECT_FALSE(fs::exists(dir / "h.csv"));
}

// Every file a command reads goes through the bounded, regular-file-only
// reader before anything looks at it: a FIFO (which would block a reader
// forever) and /dev/zero (which never ends) are refused at once, exit 2,
// naming the path. `timeout` turns a hang into a failure instead of a stuck suite.
TEST(Inputs, EveryCommandRefusesAFifoAndADeviceAtOnce) {
  const auto dir = testing::fresh_dir("cli", "fifo");
  const std::string fifo = (dir / "pipe").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto excite =
      run_formtune("excite --duration 10 --out " + testing::shell_word(dir / "run.csv") +
                   " --poses-out " + testing::shell_word(dir / "poses.csv"));
  ASSERT_EQ(excite.exit_status, 0) << excite.err;
  const std::string run_csv = testing::shell_word(dir / "run.csv");
  const std::string poses_csv = testing::shell_word(dir / "poses.csv");
  const std::string out_csv = testing::shell_word(dir / "made.csv");
  const std::string tuning =
      testing::shell_word(std::string(FORMTUNE_SOURCE_DIR) + "/tuning/pd-smcv-paper.yaml");
  for (const std::string& input : {fifo, std::string("/dev/zero")}) {
    const std::string in = testing::shell_word(input);
    for (const std::string& args :
         {"simulate " + in, "tune " + in, "gradient " + in, "sweep " + in, "identify " + in,
          "identify " + run_csv + " --validate " + in,
          "log from-poses " + in + " --commands " + run_csv + " --out " + out_csv,
          "log from-poses " + poses_csv + " --commands " + in + " --out " + out_csv,
          "excite --replay " + in + " --duration 5",
          "tune " + tuning + " --resume " + in + " --max-evaluations 2"}) {
      const auto r = testing::run_command("timeout 20 " + std::string(FORMTUNE_PROGRAM) + " " +
                                          args + " < /dev/null");
      EXPECT_EQ(r.exit_status, 2) << args << "\n" << r.err;
      EXPECT_THAT(r.err, HasSubstr("not a regular file")) << args;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
    }
  }
}

TEST(Bounds, RobustSamplesAndResampledRowsAreBoundedUpFront) {
  const fs::path dir = fresh_dir("bounds2");
  write_file(dir / "s.yaml", preset_with("  duration: 50", "  duration: 2"));
  write_file(dir / "t.yaml", std::string(kTuneHead) + "robust: {samples: 100000000000}\n");
  const std::string tune = "tune " + q(dir / "t.yaml") + " --history " + q(dir / "h.csv");
  expect_refused(run_formtune(tune, dir), tune, "robust.samples: expected at most 100000 samples");
  EXPECT_FALSE(fs::exists(dir / "h.csv"));
  ASSERT_EQ(run_formtune("excite --duration 20 --out " + q(dir / "run.csv") + " --poses-out " +
                             q(dir / "p.csv"),
                         dir)
                .exit_status,
            0);
  write_file(dir / "cmd.csv", "t,u_ref,w_ref\n0,0.1,0\n10,0.2,0.1\n");
  for (const char* rate : {"1e9", "1e6"}) {
    const std::string args = "log from-poses " + q(dir / "p.csv") + " --commands " +
                             q(dir / "cmd.csv") + " --out " + q(dir / "l.csv") + " --rate " + rate;
    expect_refused(run_formtune(args, dir), args, "rows, more than the limit of 2e+06");
    EXPECT_FALSE(fs::exists(dir / "l.csv"));
  }
}

TEST(Failures, SayWhichCascadeFailedAndWhyOrAreRefusedUpFront) {
  std::string text = preset_with("  duration: 50", "  duration: 2");
  text.replace(text.find("  - {x: 10.5, y: 1.5,"), 21, "  - {x: 10.5, y: 0.5,");
  text.replace(text.find("  - {x: 9.5, y: 0.0,"), 20, "  - {x: 9.5, y: 0.5,");
  text.replace(text.find("  - {x: 11.5, y: -0.5,"), 22, "  - {x: 11.5, y: 0.5,");
  const fs::path dir = fresh_dir("failures");
  write_file(dir / "s.yaml", text);
  write_file(dir / "t.yaml",
             std::string(kTuneHead) + "optimizer: {max_evaluations: 3, threads: 1}\n");
  const auto r = run_formtune("tune " + q(dir / "t.yaml") + " --history " + q(dir / "hh.csv"), dir);
  EXPECT_EQ(r.exit_status, 1) << r.err;
  EXPECT_THAT(
      r.err,
      HasSubstr("pd: every evaluation failed; the first (the initial gains): degenerate_formation: "
                "s.yaml: t = 0 s: degenerate formation"));
  EXPECT_THAT(r.err, HasSubstr("hh.csv"));

  const std::vector<std::pair<std::string, std::string>> refused = {
      {preset_with("  duration: 50", "  duration: 1e-300"),
       "simulation.duration: expected at least 1e-06 s (a shorter run cannot be integrated), got "
       "1e-300"},
      {preset_with("  duration: 50", "  duration: ~"),
       "simulation.duration: expected a number, got null"},
      {preset_with("  duration: 50", "  duration: 1\n  sample_time: 0.3"),
       "expected a whole number of sample_time (0.3), got 3.3333333333333335 samples"},
  };
  for (const auto& [yaml, expected] : refused) {
    write_file(dir / "bad.yaml", yaml);
    const std::string args = "simulate " + q(dir / "bad.yaml");
    expect_refused(run_formtune(args, dir), args, expected);
  }
}

// Report directories (docs/formats.md §8): a report replaces its whole
// directory, so no input and no other output of the run may lie inside it,
// and a directory holding a file formtune did not write is refused. Each is
// one line naming the option and the path, exit 2, nothing written.
TEST(ReportDirectories, NoInputOrOtherOutputOfTheRunMayLieInsideOne) {
  const fs::path dir = fresh_dir("report_roles");
  const fs::path runs = fresh_dir("report_roles_runs");  // the captured output, not in `dir`
  const std::string scenario = preset_with("  duration: 50", "  duration: 2");
  write_file(dir / "s.yaml", scenario);
  write_file(dir / "t.yaml",
             std::string(kTuneHead) + "optimizer: {max_evaluations: 3, threads: 1}\n");
  ASSERT_EQ(run_formtune("excite --duration 15 --out " + q(dir / "run.csv"), runs).exit_status, 0);
  // R: a report of this run. Q: a scenario of the user's under figures/,
  // where a report puts errors.gp. V: a log the user keeps in a directory.
  ASSERT_EQ(
      run_formtune("simulate " + q(dir / "s.yaml") + " --report " + q(dir / "R"), runs).exit_status,
      0);
  for (const char* sub : {"Q/figures", "V", "W", "U"}) fs::create_directories(dir / sub);
  write_file(dir / "Q" / "figures" / "errors.gp", scenario);
  fs::copy_file(dir / "run.csv", dir / "V" / "run.csv");
  std::string linked = scenario;
  linked.replace(linked.find("  phi: ["),
                 linked.find('\n', linked.find("  phi: [")) - linked.find("  phi: ["),
                 "  phi: {from: W/robot.yaml}");
  write_file(dir / "linked.yaml", linked);
  write_file(dir / "W" / "robot.yaml", "phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]\n");
  write_file(dir / "U" / "notes.txt", "the user's notes\n");
  struct Case {
    std::string args, expected;
  };
  const std::string inside =
      ", which the report would overwrite (a report replaces its whole "
      "directory); choose another path";
  const std::vector<Case> cases = {
      // The four of the issue: each overwrote a file, exit 0.
      {"simulate s.yaml --trace R/figures/errors.svg --report R",
       "--report R: the report directory holds the trace file R/figures/errors.svg (--trace)" +
           inside},
      {"simulate Q/figures/errors.gp --report Q",
       "--report Q: the report directory holds the scenario file Q/figures/errors.gp" + inside},
      {"tune t.yaml --history R/traces/pd-s-tuned.csv --report R",
       "--report R: the report directory holds the history R/traces/pd-s-tuned.csv (--history)" +
           inside},
      {"identify run.csv --out R/identification.json --report R",
       "--report R: the report directory holds the robot file R/identification.json (--out)" +
           inside},
      // Every command with a report directory, every kind of file.
      {"simulate linked.yaml --report W",
       "--report W: the report directory holds the input file (read for the scenario) "
       "W/robot.yaml" +
           inside},
      {"simulate s.yaml --report ./R/.. --trace x.csv",
       "--report ./R/..: the report directory holds the scenario file s.yaml" + inside},
      {"tune t.yaml --out R/results.json --report R",
       "--report R: the report directory holds the controller file R/results.json (--out)" +
           inside},
      {"tune t.yaml --report .",
       "--report .: the report directory holds the tuning file t.yaml" + inside},
      {"tune t.yaml --report s.yaml",
       "--report s.yaml: the report directory would overwrite the input file (read for the tuning "
       "file) s.yaml; choose another path"},
      {"identify V/run.csv --report V",
       "--report V: the report directory holds the log V/run.csv" + inside},
      {"identify run.csv --validate V/run.csv --report V",
       "--report V: the report directory holds the validation log V/run.csv" + inside},
      {"identify run.csv --report run.csv",
       "--report run.csv: the report directory would overwrite the log run.csv"},
      // A directory that is not (only) a report.
      {"reproduce --out U",
       "--out U: U/notes.txt was not written by formtune, and a report replaces its whole "
       "directory; move it out or choose another directory"},
      {"simulate s.yaml --report U", "--report U: U/notes.txt was not written by formtune"},
      {"tune t.yaml --report U", "--report U: U/notes.txt was not written by formtune"},
      {"identify run.csv --report U", "--report U: U/notes.txt was not written by formtune"},
      {"simulate s.yaml --report s.yaml/sub", "--report s.yaml/sub: cannot create the directory"},
      {"reproduce --out s.yaml", "--out s.yaml: exists and is not a directory"},
  };
  const auto before = formtune::testing::directory_files(dir);
  for (const Case& c : cases) {
    const auto r = run_command("cd " + q(dir) + " && " + q(FORMTUNE_PROGRAM) + " " + c.args, runs);
    expect_refused(r, c.args, c.expected);
    EXPECT_EQ(formtune::testing::changed_files(before, formtune::testing::directory_files(dir)), "")
        << c.args;
    for (const char* name : {"R", "Q", "V", "W", "U"})
      EXPECT_TRUE(formtune::testing::report_siblings(dir, name).empty()) << c.args;
  }
  EXPECT_FALSE(fs::exists(dir / "t.history.csv"));
  EXPECT_FALSE(fs::exists(dir / "x.csv"));
}

// A rerun that fails (here: no gnuplot on the PATH, exit 1) leaves the old
// report byte for byte and nothing beside it; one that succeeds replaces it
// whole: no file of the old run is left, every file is in its list.
TEST(ReportDirectories, AFailedRerunLeavesTheOldReportAndASuccessfulOneReplacesItWhole) {
  const fs::path dir = fresh_dir("report_rerun");
  const fs::path runs = fresh_dir("report_rerun_runs");
  write_file(dir / "s.yaml", preset_with("  duration: 50", "  duration: 2"));
  write_file(dir / "t.yaml",
             "scenarios: [s.yaml]\ncontroller: [pd, smc]\n"
             "tune: {k1: {lower: 0.1, upper: 20}}\n"
             "optimizer: {max_evaluations: 3, threads: 1}\n");
  write_file(dir / "t1.yaml",
             std::string(kTuneHead) + "optimizer: {max_evaluations: 3, threads: 1}\n");
  ASSERT_EQ(
      run_formtune("excite --duration 15 --seed 3 --out " + q(dir / "run.csv"), runs).exit_status,
      0);
  ASSERT_EQ(
      run_formtune("excite --duration 10 --seed 4 --out " + q(dir / "val.csv"), runs).exit_status,
      0);
  struct Case {
    std::string first, rerun;  ///< the rerun writes fewer files than the first run
    std::string stale;         ///< a file only the first run writes ("": none)
  };
  const std::vector<Case> cases = {
      {"simulate s.yaml --controller pd,smc --report R",
       "simulate s.yaml --controller pd --report R", "traces/smc.csv"},
      {"reproduce --out R", "reproduce --out R", ""},
      // The rerun runs twice (failing, then succeeding): each replaces the history.
      {"tune t.yaml --report R", "tune t1.yaml --report R --overwrite", "figures/ranking.svg"},
      {"identify run.csv --validate val.csv --report R", "identify run.csv --report R",
       "figures/validation-residuals.svg"},
  };
  auto in_dir = [&](const std::string& args, const std::string& env = "") {
    return run_command("cd " + q(dir) + " && " + env + q(FORMTUNE_PROGRAM) + " " + args, runs);
  };
  for (const Case& c : cases) {
    fs::remove_all(dir / "R");
    const auto first = in_dir(c.first);
    ASSERT_EQ(first.exit_status, 0) << c.first << "\n" << first.err;
    if (!c.stale.empty()) {
      ASSERT_TRUE(fs::exists(dir / "R" / c.stale)) << c.first;
    }
    const auto before = formtune::testing::directory_files(dir / "R");
    const auto failed = in_dir(c.rerun, "PATH=/nonexistent ");
    EXPECT_EQ(failed.exit_status, 1) << c.rerun << "\n" << failed.err;
    EXPECT_THAT(failed.err, HasSubstr("gnuplot is not on the PATH: cannot draw R/figures/"))
        << c.rerun;
    EXPECT_EQ(
        formtune::testing::changed_files(before, formtune::testing::directory_files(dir / "R")), "")
        << c.rerun << ": the failed rerun changed the old report";
    EXPECT_TRUE(formtune::testing::report_siblings(dir, "R").empty()) << c.rerun;
    const auto again = in_dir(c.rerun);
    ASSERT_EQ(again.exit_status, 0) << c.rerun << "\n" << again.err;
    if (!c.stale.empty()) {
      EXPECT_FALSE(fs::exists(dir / "R" / c.stale)) << c.rerun;
    }
    std::vector<std::string> files;
    for (const auto& [path, bytes] : formtune::testing::directory_files(dir / "R"))
      if (path != ".formtune-report") files.push_back(path);
    EXPECT_EQ(formtune::testing::report_manifest(dir / "R"), files) << c.rerun;
    EXPECT_TRUE(formtune::testing::report_siblings(dir, "R").empty()) << c.rerun;
  }
}

}  // namespace
}  // namespace formtune
