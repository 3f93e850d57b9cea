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
  const fs::path dir = fs::temp_directory_path() / ("formtune_harden_" + name + "_" + std::to_string(::getpid()));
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
    run_command("dd if=/dev/zero of=" + q(mnt_ / "fill") + " bs=1k count=" + std::to_string(64 - free_kb));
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
      {"simulate " + q(dir_ / "s.yaml") + " --trace " + q(mnt_ / "trace.csv") + " --trace-interval 0.01",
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
      EXPECT_FALSE(fs::exists(c.file) && fs::file_size(c.file) > 0 && read_text(c.file).empty()) << c.args;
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
  ASSERT_EQ(run_formtune("tune " + q(dir_ / "t.yaml") + " --history " + q(dir_ / "full.csv"), dir_).exit_status, 0);
  const std::string full = read_text(dir_ / "full.csv");
  std::size_t cut = 0;
  for (int i = 0; i < 6; ++i) cut = full.find('\n', cut) + 1;
  const std::string part = full.substr(0, cut);
  write(mnt_ / "h.csv", part);
  write(mnt_ / "w.csv", "old table\n");
  fill(1);
  // Resuming must simulate new evaluations: their rows cannot be written.
  const auto r = run_formtune("tune " + q(dir_ / "t.yaml") + " --resume " + q(mnt_ / "h.csv"), dir_);
  EXPECT_EQ(r.exit_status, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr(q(mnt_ / "h.csv").substr(1, (mnt_ / "h.csv").string().size())));
  EXPECT_EQ(read_text(mnt_ / "h.csv"), part) << "the resumed history was replaced";
  // A fresh history on the full disk: exit 1, not a success with an empty file.
  const auto fresh = run_formtune("tune " + q(dir_ / "t.yaml") + " --history " + q(mnt_ / "new.csv"), dir_);
  EXPECT_EQ(fresh.exit_status, 1) << fresh.err;
  EXPECT_FALSE(fs::exists(mnt_ / "new.csv") && read_text(mnt_ / "new.csv").find("\n") == std::string::npos);
  // A sweep table.
  write(dir_ / "w.yaml", "scenario: s.yaml\ncontrollers: [pd]\nperturbation: {disturbance_factor: {from: 1, to: 3, points: 3, time: 1}}\n");
  const auto sweep = run_formtune("sweep " + q(dir_ / "w.yaml") + " --csv " + q(mnt_ / "w.csv") + " --history " +
                                      q(dir_ / "wh.csv"), dir_);
  EXPECT_EQ(sweep.exit_status, 1) << sweep.err;
  EXPECT_EQ(read_text(mnt_ / "w.csv"), "old table\n");
}

TEST(MissingGnuplot, FiguresExitOneAndLeaveOldFiles) {
  const fs::path dir = fresh_dir("gnuplot");
  write(dir / "s.yaml", preset_with("  duration: 50", "  duration: 2"));
  write(dir / "w.yaml", "scenario: s.yaml\ncontrollers: [pd]\nperturbation: {disturbance_factor: {from: 1, to: 2, points: 2, time: 1}}\n");
  for (const char* ext : {".svg", ".png", ".dat", ".gp"}) write(dir / (std::string("fig") + ext), "old\n");
  // The program by its absolute path, with a PATH that has no gnuplot.
  const auto r = run_command("env PATH=/nonexistent '" + std::string(FORMTUNE_PROGRAM) + "' sweep " + q(dir / "w.yaml") +
                                 " --figure " + q(dir / "fig"), dir);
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
    const std::string n = std::to_string(i), previous = std::string("*x").append(std::to_string(i - 1));
    alias_bomb.append("a").append(n).append(": &x").append(n).append(" [");
    alias_bomb.append(previous).append(", ").append(previous).append("]\n");
  }
  const std::vector<Case> cases = {
      {alias_bomb + preset_with("  duration: 50", "  duration: 50"), "", "nodes (YAML aliases count once per use)"},
      // An integer overflow once made this zero samples and every ISE 0.
      {preset_with("  duration: 50", "  duration: 50\n  sample_time: 1e-300"), "", "more than the limit of 1e+07"},
      {preset_with("  duration: 50", "  duration: 1e9\n  sample_time: 0.05"), "", "more than the limit of 1e+07"},
      {preset_with("  duration: 50", "  duration: 50\n  sample_time: 1e-7"), "", "more than the limit of 1e+07"},
      {preset_with("  duration: 50", "  duration: 50"), " --trace x.csv --trace-interval 1e-9", "more than the limit"},
      {preset_with("  duration: 50", "  duration: 50"), " --trace x.csv --trace-interval nan", "--trace-interval"},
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
  const auto r = run_formtune("simulate " + q(dir / "s.yaml") + " --trace " + q(dir / "s.yaml"), dir);
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("would overwrite the scenario file"));
  EXPECT_EQ(read_text(dir / "s.yaml"), scenario);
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
  EXPECT_EQ(j["time"].get<double>(), 0.0);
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

}  // namespace
}  // namespace formtune
