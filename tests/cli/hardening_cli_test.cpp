// The program under faults (docs/formats.md §8): a full disk, a missing
// gnuplot, impossible sizes, outputs that are inputs, a failing run with
// --json. Never a signal, never exit 0 with a truncated file, and every
// pre-existing file replaced whole or left untouched.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_helpers.hpp"
#include "formtune/models/presets.hpp"

namespace formtune {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::read_text;
using testing::run_command;
using testing::run_formtune;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("formtune_harden_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string preset_with(const std::string& from, const std::string& to) {
  std::string text(find_scenario_preset("paper-exp1")->yaml);
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

/// A shell word (paths without quotes in them).
std::string q(const fs::path& p) {
  std::string word = "'";
  word += p.string();
  word += '\'';
  return word;
}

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
  write(mnt_ / "trace.csv", "old trace\n");
  write(mnt_ / "log.csv", "old log\n");
  write(dir_ / "s.yaml", preset_with("  duration: 50", "  duration: 20"));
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
  write(dir_ / "s.yaml", preset_with("  duration: 50", "  duration: 3"));
  write(dir_ / "t.yaml",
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
  write(mnt_ / "h.csv", part);
  write(mnt_ / "w.csv", "old table\n");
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
  write(dir_ / "w.yaml",
        "scenario: s.yaml\ncontrollers: [pd]\nperturbation: {disturbance_factor: {from: 1, to: 3, "
        "points: 3, time: 1}}\n");
  const auto sweep = run_formtune("sweep " + q(dir_ / "w.yaml") + " --csv " + q(mnt_ / "w.csv") +
                                      " --history " + q(dir_ / "wh.csv"),
                                  dir_);
  EXPECT_EQ(sweep.exit_status, 1) << sweep.err;
  EXPECT_EQ(read_text(mnt_ / "w.csv"), "old table\n");
}

TEST(MissingGnuplot, FiguresExitOneAndLeaveOldFiles) {
  const fs::path dir = fresh_dir("gnuplot");
  write(dir / "s.yaml", preset_with("  duration: 50", "  duration: 2"));
  write(dir / "w.yaml",
        "scenario: s.yaml\ncontrollers: [pd]\nperturbation: {disturbance_factor: {from: 1, to: 2, "
        "points: 2, time: 1}}\n");
  for (const char* ext : {".svg", ".png", ".dat", ".gp"})
    write(dir / (std::string("fig") + ext), "old\n");
  // The program by its absolute path, with a PATH that has no gnuplot.
  const auto r = run_command("env PATH=/nonexistent '" + std::string(FORMTUNE_PROGRAM) +
                                 "' sweep " + q(dir / "w.yaml") + " --figure " + q(dir / "fig"),
                             dir);
  EXPECT_EQ(r.exit_status, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("gnuplot is not on the PATH"));
  for (const char* ext : {".svg", ".png", ".dat", ".gp"})
    EXPECT_EQ(read_text(dir / (std::string("fig") + ext)), "old\n") << ext;
}

TEST(Bounds, ImpossibleSizesAreRefusedUpFront) {
  const fs::path dir = fresh_dir("bounds");
  struct Case {
    std::string yaml, args, expected;
  };
  // About 1 KB of aliases of aliases expanding to 2^42 nodes.
  std::string alias_bomb = "a0: &x0 [1, 2]\n";
  for (int i = 1; i <= 40; ++i) {
    const std::string n = std::to_string(i),
                      previous = std::string("*x").append(std::to_string(i - 1));
    alias_bomb.append("a").append(n).append(": &x").append(n).append(" [");
    alias_bomb.append(previous).append(", ").append(previous).append("]\n");
  }
  const std::vector<Case> cases = {
      {alias_bomb + preset_with("  duration: 50", "  duration: 50"), "",
       "nodes (YAML aliases count once per use)"},
      // An integer overflow once made this zero samples and every ISE 0.
      {preset_with("  duration: 50", "  duration: 50\n  sample_time: 1e-300"), "",
       "more than the limit of 1e+07"},
      {preset_with("  duration: 50", "  duration: 1e9\n  sample_time: 0.05"), "",
       "more than the limit of 1e+07"},
      {preset_with("  duration: 50", "  duration: 50\n  sample_time: 1e-7"), "",
       "more than the limit of 1e+07"},
      {preset_with("  duration: 50", "  duration: 50"), " --trace x.csv --trace-interval 1e-9",
       "more than the limit"},
      {preset_with("  duration: 50", "  duration: 50"), " --trace x.csv --trace-interval nan",
       "--trace-interval"},
      {preset_with("  duration: 50", "  duration: 50\ndisturbance: {time: 60, factor: 15}"), "",
       "disturbance.time: expected a time before the end of the run"},
  };
  for (const Case& c : cases) {
    write(dir / "s.yaml", c.yaml);
    const auto r = run_formtune("simulate " + q(dir / "s.yaml") + c.args, dir);
    EXPECT_EQ(r.exit_status, 2) << c.args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.expected)) << c.yaml.substr(c.yaml.size() - 80);
    EXPECT_FALSE(fs::exists(dir / "x.csv"));
  }
}

TEST(Outputs, AnOutputThatIsAnInputIsRefused) {
  const fs::path dir = fresh_dir("same");
  write(dir / "s.yaml", preset_with("  duration: 50", "  duration: 2"));
  const std::string scenario = read_text(dir / "s.yaml");
  const auto r =
      run_formtune("simulate " + q(dir / "s.yaml") + " --trace " + q(dir / "s.yaml"), dir);
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("would overwrite the scenario file"));
  EXPECT_EQ(read_text(dir / "s.yaml"), scenario);
}

TEST(Outputs, NoOutputMayBeAFileReadOrAnotherOutput) {
  const fs::path dir = fresh_dir("roles");
  write(dir / "s.yaml", preset_with("  duration: 50", "  duration: 2"));
  write(dir / "robot.yaml", "phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]\n");
  std::string s2 = preset_with("  duration: 50", "  duration: 2");
  const auto phi = s2.find("  phi: [");
  ASSERT_NE(phi, std::string::npos);
  s2.replace(phi, s2.find('\n', phi) - phi, "  phi: {from: robot.yaml}");
  write(dir / "s2.yaml", s2);
  write(dir / "t.yaml",
        "scenarios: [s.yaml, {scenario: s2.yaml, weight: 2}]\ncontroller: pd\ntune: {k1: {lower: "
        "0.1, upper: 20}}\n"
        "optimizer: {max_evaluations: 3, threads: 1}\n");
  write(dir / "w.yaml",
        "scenario: s2.yaml\ncontrollers: [pd]\n"
        "perturbation: {disturbance_factor: {from: 1, to: 2, points: 2, time: 1}}\n");
  write(dir / "cmd.csv", "t,u_ref,w_ref\n0,0.1,0\n1,0.2,0.1\n2,0.1,0\n");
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

/// The run's stderr is one line holding `expected`, with exit status 2.
void expect_refused(const testing::ProgramRun& r, const std::string& args,
                    const std::string& expected) {
  EXPECT_EQ(r.exit_status, 2) << args << "\n" << r.err;
  EXPECT_THAT(r.err, HasSubstr(expected)) << args;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
}

const char* const kTuneHead =
    "scenarios: [s.yaml]\ncontroller: pd\ntune: {k1: {lower: 0.1, upper: 20}}\n";

TEST(Bounds, RobustSamplesAndResampledRowsAreBoundedUpFront) {
  const fs::path dir = fresh_dir("bounds2");
  write(dir / "s.yaml", preset_with("  duration: 50", "  duration: 2"));
  write(dir / "t.yaml", std::string(kTuneHead) + "robust: {samples: 100000000000}\n");
  const std::string tune = "tune " + q(dir / "t.yaml") + " --history " + q(dir / "h.csv");
  expect_refused(run_formtune(tune, dir), tune, "robust.samples: expected at most 100000 samples");
  EXPECT_FALSE(fs::exists(dir / "h.csv"));
  ASSERT_EQ(run_formtune("excite --duration 20 --out " + q(dir / "run.csv") + " --poses-out " +
                             q(dir / "p.csv"),
                         dir)
                .exit_status,
            0);
  write(dir / "cmd.csv", "t,u_ref,w_ref\n0,0.1,0\n10,0.2,0.1\n");
  for (const char* rate : {"1e9", "1e6"}) {
    const std::string args = "log from-poses " + q(dir / "p.csv") + " --commands " +
                             q(dir / "cmd.csv") + " --out " + q(dir / "l.csv") + " --rate " + rate;
    expect_refused(run_formtune(args, dir), args, "rows, more than the limit of 2e+06");
    EXPECT_FALSE(fs::exists(dir / "l.csv"));
  }
}

TEST(Options, RangeErrorsAreShortAndIntegersAreNeverClamped) {
  const fs::path dir = fresh_dir("options");
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases = {
      {"simulate paper-exp1 --trace-interval 0",
       "--trace-interval: expected a number > 0, got '0'"},
      {"tune t.yaml --threads 0", "--threads: expected a whole number >= 1, got '0'"},
      {"tune t.yaml --threads -1", "--threads: expected a whole number >= 1, got '-1'"},
      {"tune t.yaml --threads 1.5", "--threads: expected a whole number >= 1, got '1.5'"},
      {"tune t.yaml --max-evaluations 0",
       "--max-evaluations: expected a whole number >= 1, got '0'"},
      {"tune t.yaml --max-evaluations 99999999999",
       "--max-evaluations: expected a whole number in [1, 2147483647]"},
      {"sweep w.yaml --threads 0", "--threads: expected a whole number >= 1, got '0'"},
      {"identify run.csv --max-iterations 0",
       "--max-iterations: expected a whole number >= 1, got '0'"},
      {"identify run.csv --loss-scale 0", "--loss-scale: expected a number > 0, got '0'"},
      {"excite --noise-u -1", "--noise-u: expected a number >= 0, got '-1'"},
      {"excite --noise-ar 1", "--noise-ar: expected a number in [0, 1), got '1'"},
      {"excite --rate nan", "--rate: expected a number > 0, got 'nan'"},
      {"log from-poses p.csv --commands c.csv --out l.csv --degree 6",
       "--degree: expected a whole number in [1, 5]"},
      {"excite --seed -1",
       "--seed: expected a whole number in [0, 18446744073709551615], got '-1'"},
      {"excite --seed 18446744073709551616", "got '18446744073709551616'"},
      {"excite --seed 99999999999999999999999", "got '99999999999999999999999'"},
  };
  for (const Case& c : cases) {
    const auto r = run_formtune(c.args, dir);
    expect_refused(r, c.args, c.expected);
    EXPECT_THAT(r.err, ::testing::Not(HasSubstr("1797693134862315"))) << c.args;
  }
  const auto top = run_formtune("excite --duration 1 --seed 18446744073709551615", dir);
  ASSERT_EQ(top.exit_status, 0) << top.err;
  EXPECT_THAT(top.out, HasSubstr("seed 18446744073709551615;"));
}

TEST(Options, ContradictionsAndEmptyListItemsAreRefused) {
  const fs::path dir = fresh_dir("contra");
  write(dir / "ctl.yaml",
        "cascade: pd\na: 0.2\nphi_model: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]\n"
        "gains: {k1: 1, lambda_pF: 1, lambda_iF: 1, QD: 7, lambda_pV: 1, lambda_iV: 1}\n");
  ASSERT_EQ(run_formtune("excite --duration 20 --out " + q(dir / "run.csv"), dir).exit_status, 0);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"simulate paper-exp1 --controller pd --controller-file " + q(dir / "ctl.yaml"),
       "--controller and --controller-file: give one"},
      {"simulate paper-exp1 --controller pd,,smc",
       "--controller: expected a comma-separated list without empty items"},
      {"excite --phi 1,,2,3,4,5,6", "--phi: expected a comma-separated list without empty items"},
      {"identify " + q(dir / "run.csv") + " --fix phi3=0 --fix phi3=1",
       "phi3 is already held by --fix phi3=0"},
  };
  for (const auto& [args, expected] : cases)
    expect_refused(run_formtune(args, dir), args, expected);
}

TEST(TuningFile, WholeNumbersSayTheirLimitAndSeedsAreExact) {
  const fs::path dir = fresh_dir("tunefile");
  write(dir / "s.yaml", preset_with("  duration: 50", "  duration: 1"));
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
    write(dir / "t.yaml", kTuneHead + tail);
    const std::string args = "tune " + q(dir / "t.yaml") + " --history " + q(dir / "h.csv");
    expect_refused(run_formtune(args, dir), tail, expected);
  }
  for (const char* seed : {"18446744073709551615", "9007199254740993"}) {
    write(dir / "t.yaml",
          kTuneHead + std::string("robust: {samples: 1, seed: ") + seed + "}\n" + quick);
    const auto r =
        run_formtune("tune " + q(dir / "t.yaml") + " --history " + q(dir / "h.csv"), dir);
    EXPECT_EQ(r.exit_status, 0) << seed << "\n" << r.err;
  }
}

TEST(Tune, WeightedLabelsKeepTheColumnsApart) {
  const fs::path dir = fresh_dir("labels");
  write(dir / "s.yaml", preset_with("  duration: 50", "  duration: 1"));
  write(dir / "t.yaml",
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

TEST(Failures, SayWhichCascadeFailedAndWhyOrAreRefusedUpFront) {
  std::string text = preset_with("  duration: 50", "  duration: 2");
  text.replace(text.find("  - {x: 10.5, y: 1.5,"), 21, "  - {x: 10.5, y: 0.5,");
  text.replace(text.find("  - {x: 9.5, y: 0.0,"), 20, "  - {x: 9.5, y: 0.5,");
  text.replace(text.find("  - {x: 11.5, y: -0.5,"), 22, "  - {x: 11.5, y: 0.5,");
  const fs::path dir = fresh_dir("failures");
  write(dir / "s.yaml", text);
  write(dir / "t.yaml", std::string(kTuneHead) + "optimizer: {max_evaluations: 3, threads: 1}\n");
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
    write(dir / "bad.yaml", yaml);
    const std::string args = "simulate " + q(dir / "bad.yaml");
    expect_refused(run_formtune(args, dir), args, expected);
  }
}

TEST(Csv, ARowLongerThanTheHeaderIsRefused) {
  const fs::path dir = fresh_dir("csv");
  std::string log = "t,u_ref,w_ref,u,w\n";
  for (int k = 0; k < 40; ++k)
    log += std::to_string(0.1 * k) + ",0.1,0.1,0.1,0.1" + (k == 7 ? ",9" : "") + "\n";
  write(dir / "extra.csv", log);
  const std::string args = "identify " + q(dir / "extra.csv");
  expect_refused(run_formtune(args, dir), args,
                 "extra.csv: line 9: expected 5 cells (as in the header), got 6");
}

TEST(SimulateJson, AFailedRunPrintsItsStatusTimeAndMessage) {
  std::string text = preset_with("  - {x: 10.5, y: 1.5,", "  - {x: 10.5, y: 0.5,");
  text.replace(text.find("  - {x: 9.5, y: 0.0,"), 20, "  - {x: 9.5, y: 0.5,");
  text.replace(text.find("  - {x: 11.5, y: -0.5,"), 22, "  - {x: 11.5, y: 0.5,");
  const fs::path dir = fresh_dir("json");
  write(dir / "c.yaml", text);
  const auto r = run_formtune("simulate " + q(dir / "c.yaml") + " --json", dir);
  EXPECT_EQ(r.exit_status, 1);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "degenerate_formation");
  EXPECT_EQ(j["t"].get<double>(), 0.0);
  EXPECT_FALSE(j.contains("time"));
  EXPECT_THAT(j["message"].get<std::string>(), HasSubstr("collinear robots"));
  const auto ok = nlohmann::json::parse(run_formtune("simulate paper-exp1 --json", dir).out);
  EXPECT_EQ(ok["status"], "ok");
}

TEST(Interrupt, SimulateHonoursCtrlCInALongRun) {
  const fs::path dir = fresh_dir("sigint");
  // 1e6 samples: minutes of work, stopped within the second.
  write(dir / "s.yaml", preset_with("  duration: 50", "  duration: 10000\n  sample_time: 0.01"));
  std::string command = q(FORMTUNE_PROGRAM);
  command += " simulate " + q(dir / "s.yaml");
  command += " & p=$!; sleep 1; kill -INT $p; wait $p";
  const auto r = run_command(command, dir);
  EXPECT_EQ(r.exit_status, 130) << r.err;
  EXPECT_THAT(r.err, HasSubstr("interrupted"));
}

TEST(Interrupt, SimulateJsonPrintsTheInterruptedRun) {
  const fs::path dir = fresh_dir("sigint_json");
  write(dir / "s.yaml", preset_with("  duration: 50", "  duration: 10000\n  sample_time: 0.01"));
  std::string command = q(FORMTUNE_PROGRAM);
  command += " simulate " + q(dir / "s.yaml") + " --json";
  command += " & p=$!; sleep 1; kill -INT $p; wait $p";
  const auto r = run_command(command, dir);
  EXPECT_EQ(r.exit_status, 130) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_GT(j["t"].get<double>(), 0.0);
  EXPECT_THAT(j["message"].get<std::string>(), HasSubstr("interrupted"));
}

}  // namespace
}  // namespace formtune
