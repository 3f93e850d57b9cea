// Ctrl-C (src/cli/interrupt.cpp): a long simulate stops within the second
// with exit 130, and --json still prints the interrupted run; Ctrl-C while a
// report is written leaves the old report and nothing beside it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "fixtures/cli_prelude.hpp"
#include "cli_helpers.hpp"
#include "fixtures/cli_checks.hpp"
#include "fixtures/report_checks.hpp"
#include "fixtures/test_files.hpp"
#include "fixtures/test_scenarios.hpp"

namespace formtune {
namespace {

using namespace formtune::cli_test;  // fixtures/cli_prelude.hpp

TEST(Interrupt, SimulateHonoursCtrlCInALongRun) {
  const fs::path dir = fresh_dir("sigint");
  // 1e6 samples: minutes of work, stopped within the second.
  write_file(dir / "s.yaml",
             preset_with("  duration: 50", "  duration: 10000\n  sample_time: 0.01"));
  std::string command = q(FORMTUNE_PROGRAM);
  command += " simulate " + q(dir / "s.yaml");
  command += " & p=$!; sleep 1; kill -INT $p; wait $p";
  const auto r = run_command(command, dir);
  EXPECT_EQ(r.exit_status, 130) << r.err;
  EXPECT_THAT(r.err, HasSubstr("interrupted"));
}

TEST(Interrupt, SimulateJsonPrintsTheInterruptedRun) {
  const fs::path dir = fresh_dir("sigint_json");
  write_file(dir / "s.yaml",
             preset_with("  duration: 50", "  duration: 10000\n  sample_time: 0.01"));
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

// Ctrl-C at a terminal signals the whole foreground process group: here the
// program runs in a session of its own (setsid) and the group gets SIGINT
// while gnuplot draws the first figure (a gnuplot that waits 20 s first,
// first on the PATH). The rerun ends with 130; the old report is as it was
// and no new directory is left beside it.
TEST(Interrupt, CtrlCWhileAReportIsWrittenLeavesTheOldOne) {
  const fs::path dir = fresh_dir("sigint_report");
  write_file(dir / "s.yaml", preset_with("  duration: 50", "  duration: 2"));
  const auto first = run_command("cd " + q(dir) + " && " + q(FORMTUNE_PROGRAM) +
                                     " simulate s.yaml --controller pd,smc --report R",
                                 dir / "run");
  ASSERT_EQ(first.exit_status, 0) << first.err;
  const auto before = formtune::testing::directory_files(dir / "R");
  fs::create_directories(dir / "bin");
  const std::string gnuplot = run_command("command -v gnuplot", dir / "run").out;
  ASSERT_FALSE(gnuplot.empty()) << "gnuplot (gnuplot-nox) is needed";
  write_file(dir / "bin" / "gnuplot", "#!/bin/sh\n[ \"$1\" = --version ] && exec " +
                                          gnuplot.substr(0, gnuplot.size() - 1) +
                                          " --version\nsleep 20\nexec " +
                                          gnuplot.substr(0, gnuplot.size() - 1) + " \"$@\"\n");
  fs::permissions(dir / "bin" / "gnuplot", fs::perms::owner_all);
  std::string command = "cd " + q(dir) + "; PATH=" + q(dir / "bin") + ":\"$PATH\" setsid " +
                        q(FORMTUNE_PROGRAM) + " simulate s.yaml --controller pd --report R";
  command += " & p=$!; sleep 2; kill -INT -$p; wait $p";
  const auto r = run_command(command, dir / "run");
  EXPECT_EQ(r.exit_status, 130) << r.err;
  EXPECT_THAT(r.err, HasSubstr("--report R: interrupted; the report was not written and R is left "
                               "as it was"));
  EXPECT_EQ(formtune::testing::changed_files(before, formtune::testing::directory_files(dir / "R")),
            "");
  EXPECT_TRUE(formtune::testing::report_siblings(dir, "R").empty());
}

}  // namespace
}  // namespace formtune
