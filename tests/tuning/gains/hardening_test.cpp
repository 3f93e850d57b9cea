// Histories under faults (history.hpp): Ctrl-C in the first evaluation, a
// resume interrupted by SIGINT or SIGKILL before anything new (the old
// history stays byte for byte), two processes on one history (the second is
// refused), an output that is an input, edited rows replayed by sweep and
// tune --resume (refused).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "formtune/formats/tuning_json.hpp"
#include "formtune/models/number_text.hpp"
#include "tests/tuning/gains/test_scenarios.hpp"

namespace {

namespace fs = std::filesystem;
using formtune::testing::ProgramRun;
using formtune::testing::run_command;
using formtune::testing::short_paper_yaml;
using formtune::testing::test_dir;
using formtune::testing::write_file;
using ::testing::HasSubstr;
constexpr auto read = &formtune::testing::read_text_file;
constexpr auto run = &formtune::testing::run_program;

/// A shell word (paths without quotes in them).
std::string q(const fs::path& p) {
  std::string word = "'";
  word += p.string();
  word += '\'';
  return word;
}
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

/// Field k (0-based, unquoted fields only before it) of a CSV row replaced.
std::string with_field(const std::string& row, std::size_t k, const std::string& value) {
  std::size_t start = 0;
  for (std::size_t i = 0; i < k; ++i) start = row.find(',', start) + 1;
  const std::size_t end = row.find(',', start);
  return row.substr(0, start) + value + row.substr(end);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string t;
  for (const auto& l : lines) t += l + "\n";
  return t;
}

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

}  // namespace
