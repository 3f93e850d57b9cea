// `formtune tune --resume`: a run killed midway and resumed gives
// the uninterrupted run's result bit for bit; a torn last row is tolerated; a
// corrupt or foreign history is refused with one line and exit 2.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fixtures/test_files.hpp"
#include "fixtures/test_scenarios.hpp"
#include "fixtures/tune_output.hpp"
#include "formtune/formats/tuning_history.hpp"

namespace {

using formtune::testing::ProgramRun;
using formtune::testing::short_paper_yaml;
using formtune::testing::test_dir;
using formtune::testing::write_file;
using ::testing::HasSubstr;
constexpr auto read = &formtune::testing::read_text_file;
constexpr auto run = &formtune::testing::run_program;
namespace fs = std::filesystem;

constexpr auto comparable = &formtune::testing::comparable_tune_json;
using formtune::testing::lines_of;

/// History rows without the wall-time column (the second last).
std::vector<std::string> rows_without_seconds(const std::string& text) {
  std::vector<std::string> rows;
  for (std::string line : lines_of(text)) {
    std::vector<std::size_t> commas;
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '"') quoted = !quoted;
      if (line[i] == ',' && !quoted) commas.push_back(i);
    }
    if (commas.size() >= 2)
      line.erase(commas[commas.size() - 2], commas.back() - commas[commas.size() - 2]);
    rows.push_back(line);
  }
  return rows;
}

class Resume : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_dir(std::string("resume_") +
                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
    write_file(dir_ / "a.yaml", short_paper_yaml(3.0, "pd-smcv"));
    write_file(dir_ / "b.yaml", short_paper_yaml(2.0, "pd-smcv"));
    write_file(dir_ / "t.yaml", tuning_yaml(30));
    full_ = run(dir_, "tune '" + (dir_ / "t.yaml").string() + "' --json --history '" +
                          (dir_ / "full.csv").string() + "'");
    ASSERT_EQ(full_.exit_status, 0) << full_.err;
    full_history_ = read(dir_ / "full.csv");
  }
  static std::string tuning_yaml(int budget) {
    return "scenarios: [a.yaml, {scenario: b.yaml, weight: 2}]\ncontroller: [pd, pd-smcv]\n"
           "tune: {k1: {lower: 0.1, upper: 20}, kV: {lower: 0.05, upper: 10, per_component: "
           "true}}\n"
           "robust: {samples: 2, phi_spread: 0.2, seed: 3}\n"
           "optimizer: {max_evaluations: " +
           std::to_string(budget) + ", threads: 2}\n";
  }
  ProgramRun resume(const fs::path& history, const std::string& extra = "") {
    return run(dir_, "tune '" + (dir_ / "t.yaml").string() + "' --json --resume '" +
                         history.string() + "'" + extra);
  }
  fs::path dir_;
  ProgramRun full_;
  std::string full_history_;
};

TEST_F(Resume, HistoryHasHeaderThenFingerprint) {
  const auto lines = lines_of(full_history_);
  ASSERT_GE(lines.size(), 3u);
  EXPECT_THAT(lines[0], HasSubstr("controller,evaluation,stage,algorithm,k1,kV_u,kV_w,cost,ok"));
  EXPECT_THAT(lines[1], HasSubstr("# formtune tune history v1 fingerprint="));
  const nlohmann::json j = nlohmann::json::parse(full_.out);
  EXPECT_EQ(lines.size(), 2u + j["results"][0]["evaluations"].get<std::size_t>() +
                              j["results"][1]["evaluations"].get<std::size_t>());
}

TEST_F(Resume, TruncatedAtEveryKindOfPointGivesTheUninterruptedResult) {
  const auto lines = lines_of(full_history_);
  // Cut in the first cascade, at its end, in the second cascade; with a torn
  // last line (a row cut mid-way) or cleanly; and right after the header.
  for (std::size_t keep : {2u, 3u, 12u, 32u, 33u, 47u}) {
    for (bool torn : {false, true}) {
      std::string text;
      for (std::size_t i = 0; i < keep; ++i) text += lines[i] + "\n";
      if (torn && keep < lines.size()) text += lines[keep].substr(0, lines[keep].size() / 2);
      const fs::path h = dir_ / ("cut" + std::to_string(keep) + (torn ? "t" : "") + ".csv");
      write_file(h, text);
      const ProgramRun r = resume(h);
      ASSERT_EQ(r.exit_status, 0) << keep << torn << r.err;
      EXPECT_EQ(comparable(r.out), comparable(full_.out)) << "cut after line " << keep;
      // The resumed history is the uninterrupted one (up to wall times).
      EXPECT_EQ(rows_without_seconds(read(h)), rows_without_seconds(full_history_)) << keep;
      for (const auto& e : fs::directory_iterator(dir_))  // no temporary or lock left behind
        EXPECT_TRUE(e.path().filename().string().find(".tmp-") == std::string::npos &&
                    e.path().extension() != ".lock")
            << e.path();
    }
  }
}

TEST(ResumeMultistart, AHistoryCutInsideTheStartsResumesToTheUninterruptedResult) {
  // The starts of a multistart stage are chosen from the evaluated points,
  // replayed ones included: a resume must choose the same ones.
  const fs::path dir = test_dir("resume_multistart");
  write_file(dir / "a.yaml", short_paper_yaml(3.0, "pd-smcv"));
  write_file(dir / "t.yaml",
             "scenarios: [a.yaml]\ncontroller: pd-smcv\n"
             "tune: {k1: {lower: 0.1, upper: 20}, kV: {lower: 0.05, upper: 10}}\n"
             "optimizer: {algorithm: [GN_DIRECT_L, LD_SLSQP], max_evaluations: 40, "
             "multistart: 3, threads: 2}\n");
  const std::string tune = "tune '" + (dir / "t.yaml").string() + "' --json ";
  const ProgramRun full = run(dir, tune + "--history '" + (dir / "full.csv").string() + "'");
  ASSERT_EQ(full.exit_status, 0) << full.err;
  const auto j = nlohmann::json::parse(full.out);
  ASSERT_EQ(j["results"][0]["stages"].size(), 4u) << full.out;  // DIRECT, then 3 starts
  const auto lines = lines_of(read(dir / "full.csv"));
  // Cut in DIRECT's stage, and inside the second and third starts' rows.
  std::vector<std::size_t> stage2;
  for (std::size_t i = 2; i < lines.size(); ++i)
    if (lines[i].find(",LD_SLSQP,") != std::string::npos) stage2.push_back(i);
  ASSERT_GE(stage2.size(), 4u);
  for (const std::size_t keep : {stage2.front() - 3, stage2[stage2.size() / 2], stage2.back()}) {
    std::string text;
    for (std::size_t i = 0; i < keep; ++i) text += lines[i] + "\n";
    const fs::path h = dir / ("cut" + std::to_string(keep) + ".csv");
    write_file(h, text);
    const ProgramRun r = run(dir, tune + "--resume '" + h.string() + "'");
    ASSERT_EQ(r.exit_status, 0) << keep << r.err;
    EXPECT_EQ(comparable(r.out), comparable(full.out)) << "cut after line " << keep;
    EXPECT_EQ(rows_without_seconds(read(h)), rows_without_seconds(read(dir / "full.csv"))) << keep;
  }
}

TEST_F(Resume, ResumingACompleteHistorySimulatesOnlyTheChecks) {
  const fs::path h = dir_ / "copy.csv";
  write_file(h, full_history_);
  const ProgramRun r = resume(h, " --history '" + (dir_ / "again.csv").string() + "'");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(comparable(r.out), comparable(full_.out));
  EXPECT_EQ(rows_without_seconds(read(dir_ / "again.csv")), rows_without_seconds(full_history_));
  // Replayed, not simulated again: even the recorded wall times are the old
  // ones (only each cascade's evaluation 0 is re-simulated, as a check).
  const auto again = lines_of(read(dir_ / "again.csv")), old = lines_of(full_history_);
  ASSERT_EQ(again.size(), old.size());
  for (std::size_t i = 0; i < old.size(); ++i)
    if (old[i].find(",initial,") == std::string::npos) {
      EXPECT_EQ(again[i], old[i]) << i;
    }
  EXPECT_EQ(read(h), full_history_);  // the input is left alone
}

TEST_F(Resume, KilledProcessResumesToTheUninterruptedResult) {
  const fs::path h = dir_ / "killed.csv";
  const std::string tuning = (dir_ / "t.yaml").string(), history = h.string();
  // Kill it once the second cascade has started: the shell polls the history
  // every 5 ms (for at most 120 s) and says whether it killed the run.
  const std::string q_history = "'" + history + "'";
  const ProgramRun killer = formtune::testing::run_command(
      std::string("'") + FORMTUNE_PROGRAM + "' tune '" + tuning + "' --history " + q_history +
          " --threads 1 >/dev/null 2>&1 & p=$!\n"
          "i=0\n"
          "while [ $i -lt 24000 ]; do\n"
          "  if grep -q '^pd-smcv,3,' " +
          q_history +
          " 2>/dev/null; then\n"
          "    kill -KILL $p; wait $p; echo killed; exit 0\n"
          "  fi\n"
          "  kill -0 $p 2>/dev/null || break\n"
          "  sleep 0.005; i=$((i + 1))\n"
          "done\n"
          "kill -KILL $p 2>/dev/null; wait $p; echo ended",
      dir_ / "killer");
  ASSERT_EQ(killer.out, "killed\n") << "the run ended before it could be killed" << killer.err;
  const ProgramRun r = resume(h);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(comparable(r.out), comparable(full_.out));
  EXPECT_EQ(rows_without_seconds(read(h)), rows_without_seconds(full_history_));
}

TEST_F(Resume, ForeignHistoryIsRefused) {
  // The same gains, another budget: another optimizer path.
  write_file(dir_ / "t2.yaml", tuning_yaml(20));
  ASSERT_EQ(run(dir_, "tune '" + (dir_ / "t2.yaml").string() + "' --history '" +
                          (dir_ / "other.csv").string() + "'")
                .exit_status,
            0);
  const ProgramRun r = resume(dir_ / "other.csv");
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_THAT(r.err, HasSubstr("other.csv:2: the history belongs to another tuning problem"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(r.out.empty());

  // Other tuned gains: other columns.
  write_file(dir_ / "t3.yaml",
             "scenarios: [a.yaml]\ncontroller: pd\ntune: {k1: {}}\n"
             "optimizer: {max_evaluations: 3}\n");
  ASSERT_EQ(run(dir_, "tune '" + (dir_ / "t3.yaml").string() + "' --history '" +
                          (dir_ / "k1.csv").string() + "'")
                .exit_status,
            0);
  const ProgramRun r3 = resume(dir_ / "k1.csv");
  EXPECT_EQ(r3.exit_status, 2);
  EXPECT_THAT(r3.err, HasSubstr("k1.csv:1: the history belongs to another tuning problem"));
}

TEST_F(Resume, CorruptHistoryIsRefused) {
  const auto lines = lines_of(full_history_);
  auto with_line = [&](std::size_t i, const std::string& replacement) {
    std::string text;
    for (std::size_t k = 0; k < 10; ++k) text += (k == i ? replacement : lines[k]) + "\n";
    return text;
  };
  struct Case {
    std::string name, text, message;
  };
  // Field k (0-based) of a row without quotes replaced.
  auto replace_field = [](const std::string& row, std::size_t k, const std::string& value) {
    std::vector<std::string> f;
    std::stringstream in(row);
    for (std::string x; std::getline(in, x, ',');) f.push_back(x);
    if (!row.empty() && row.back() == ',') f.emplace_back();
    f.at(k) = value;
    std::string out;
    for (std::size_t i = 0; i < f.size(); ++i) out += (i ? "," : "") + f[i];
    return out;
  };
  const std::vector<Case> cases = {
      {"not_csv", "hello\n", "not a formtune tuning history"},
      {"no_fingerprint", with_line(1, "pd,0,0,initial,1,1.5,1.5,1,1,1,0.1,"),
       ":2: corrupt history: expected the fingerprint line"},
      {"garbage_row", with_line(4, "pd,2,1,GN_DIRECT_L,oops"), ":5: corrupt history: expected 12"},
      {"bad_number", with_line(4, "pd,2,1,GN_DIRECT_L,x,1,1,1,1,1,1,"),
       ":5: corrupt history: column k1: 'x' is not a number"},
      {"out_of_order", with_line(4, lines[5]),
       ":5: corrupt history: evaluation 3 where 2 was expected"},
      {"changed_cost", with_line(2, replace_field(lines[2], 7, "0.5")),
       ":3: evaluation 0 of pd re-simulates to cost"},
      {"changed_gain", with_line(5, replace_field(lines[5], 4, "0.5")),
       ":6: evaluation 3 of pd holds other gains than the optimizer asks for"},
  };
  for (const Case& c : cases) {
    const fs::path h = dir_ / (c.name + ".csv");
    write_file(h, c.text);
    const ProgramRun r = resume(h);
    EXPECT_EQ(r.exit_status, 2) << c.name << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(h.string())) << c.name;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.name;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.name << ": " << r.err;
    EXPECT_EQ(read(h), c.text) << c.name << ": a refused history is left alone";
  }
  const ProgramRun missing = resume(dir_ / "nope.csv");
  EXPECT_EQ(missing.exit_status, 2);
  EXPECT_THAT(missing.err, HasSubstr("nope.csv: cannot open the history file to resume from"));
}

TEST(ResumeFingerprint, ChangesWithTheProblemNotWithThreads) {
  formtune::tuning::TuningProblem p;
  formtune::tuning::WeightedScenario ws;
  ws.label = "x";
  p.scenarios.push_back(ws);
  p.cascades = {*formtune::parse_cascade_name("pd")};
  const std::string f0 = formtune::tuning::problem_fingerprint(p);
  p.optimizer.threads = 7;
  EXPECT_EQ(formtune::tuning::problem_fingerprint(p), f0);
  p.scenarios[0].weight = 2.0;
  EXPECT_NE(formtune::tuning::problem_fingerprint(p), f0);
  EXPECT_EQ(f0.size(), 16u);
}

}  // namespace
