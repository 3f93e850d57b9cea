// `mpirun -n 2 formtune tune`: bit-identical to the single-process
// run, also when resuming a cut history; skipped when built without MPI.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fixtures/test_scenarios.hpp"
#include "fixtures/tune_output.hpp"

namespace {

#ifdef FORMTUNE_MPIEXEC
using formtune::testing::short_paper_yaml;
using formtune::testing::test_dir;
using formtune::testing::write_file;
namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int shell(const std::string& cmd) { return formtune::testing::run_command(cmd).exit_status; }

constexpr auto comparable = &formtune::testing::comparable_tune_json;

/// History rows up to the cost, ok and steps columns (not the wall time).
std::vector<std::string> rows(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    // The comma before the failure field (which may be quoted), then the one
    // before the wall time.
    std::size_t failure = line.find(",\"");
    if (failure == std::string::npos) failure = line.rfind(',');
    const std::size_t seconds = failure == std::string::npos || failure == 0
                                    ? std::string::npos
                                    : line.rfind(',', failure - 1);
    out.push_back(seconds == std::string::npos ? line : line.substr(0, seconds));
  }
  return out;
}

std::string mpirun(int ranks) {
  // As root and with more ranks than cores, Open MPI needs these flags; the
  // timeout makes sure a broken run cannot hang the suite.
  return "timeout 300 '" + std::string(FORMTUNE_MPIEXEC) +
         "' --allow-run-as-root --oversubscribe -n " + std::to_string(ranks) + " ";
}
#endif

TEST(Mpi, TwoRanksGiveTheSingleProcessResultBitForBit) {
#ifndef FORMTUNE_MPIEXEC
  GTEST_SKIP() << "built without MPI (FORMTUNE_WITH_MPI)";
#else
  const auto dir = test_dir("mpi_two_ranks");
  write_file(dir / "a.yaml", short_paper_yaml(3.0, "pd-smcv"));
  write_file(dir / "b.yaml", short_paper_yaml(2.0, "pd-smcv"));
  write_file(
      dir / "t.yaml",
      "scenarios: [a.yaml, {scenario: b.yaml, weight: 2}]\ncontroller: [pd, pd-smcv]\n"
      "tune: {k1: {lower: 0.1, upper: 20}, kV: {lower: 0.05, upper: 10, per_component: true}}\n"
      "robust: {samples: 3, phi_spread: 0.2, seed: 5}\n"
      "optimizer: {max_evaluations: 25, threads: 2}\n");
  const std::string program =
      std::string("'") + FORMTUNE_PROGRAM + "' tune '" + (dir / "t.yaml").string() + "' --json";
  ASSERT_EQ(shell(program + " --history '" + (dir / "1.csv").string() + "' > '" +
                  (dir / "1.json").string() + "'"),
            0);
  ASSERT_EQ(shell(mpirun(2) + program + " --history '" + (dir / "2.csv").string() + "' > '" +
                  (dir / "2.json").string() + "' 2> '" + (dir / "2.err").string() + "'"),
            0)
      << read(dir / "2.err");
  EXPECT_EQ(comparable(read(dir / "2.json")), comparable(read(dir / "1.json")));
  EXPECT_EQ(rows(read(dir / "2.csv")), rows(read(dir / "1.csv")));

  // Cut the single-process history and resume it on 2 ranks (3 ranks: jobs
  // spread unevenly): the same result again.
  const std::string history = read(dir / "1.csv");
  std::size_t cut = 0;
  for (int i = 0; i < 20; ++i) cut = history.find('\n', cut) + 1;
  write_file(dir / "cut.csv", history.substr(0, cut + 10));
  ASSERT_EQ(shell(mpirun(3) + program + " --resume '" + (dir / "cut.csv").string() + "' > '" +
                  (dir / "3.json").string() + "' 2> '" + (dir / "3.err").string() + "'"),
            0)
      << read(dir / "3.err");
  EXPECT_EQ(comparable(read(dir / "3.json")), comparable(read(dir / "1.json")));
  EXPECT_EQ(rows(read(dir / "cut.csv")), rows(history));
#endif
}

TEST(Mpi, SweepOnTwoRanksIsTheSingleProcessTable) {
#ifndef FORMTUNE_MPIEXEC
  GTEST_SKIP() << "built without MPI (FORMTUNE_WITH_MPI)";
#else
  const auto dir = test_dir("mpi_sweep");
  write_file(dir / "s.yaml", short_paper_yaml(3.0, "pd"));
  write_file(dir / "w.yaml",
             "scenario: s.yaml\ncontrollers: [pd, pd-smcv, smc-di]\n"
             "perturbation: {phi_spread: {spread: 0.3, samples: 5, seed: 2}}\nthreads: 1\n");
  const std::string program =
      std::string("'") + FORMTUNE_PROGRAM + "' sweep '" + (dir / "w.yaml").string() + "'";
  ASSERT_EQ(shell(program + " --csv '" + (dir / "1.csv").string() + "' --history '" +
                  (dir / "h1.csv").string() + "' > /dev/null"),
            0);
  ASSERT_EQ(
      shell(mpirun(2) + program + " --csv '" + (dir / "2.csv").string() + "' --history '" +
            (dir / "h2.csv").string() + "' > /dev/null 2> '" + (dir / "2.err").string() + "'"),
      0)
      << read(dir / "2.err");
  EXPECT_EQ(read(dir / "2.csv"), read(dir / "1.csv"));
  // Resume a cut history on 2 ranks: the same table.
  const std::string history = read(dir / "h1.csv");
  std::size_t cut = 0;
  for (int i = 0; i < 8; ++i) cut = history.find('\n', cut) + 1;
  write_file(dir / "cut.csv", history.substr(0, cut + 7));
  ASSERT_EQ(
      shell(mpirun(2) + program + " --csv '" + (dir / "3.csv").string() + "' --resume '" +
            (dir / "cut.csv").string() + "' > /dev/null 2> '" + (dir / "3.err").string() + "'"),
      0)
      << read(dir / "3.err");
  EXPECT_EQ(read(dir / "3.csv"), read(dir / "1.csv"));
#endif
}

}  // namespace
