// Ctrl-C (src/cli/interrupt.cpp): a long simulate stops within the second
// with exit 130, and --json still prints the interrupted run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "fixtures/cli_prelude.hpp"
#include "cli_helpers.hpp"
#include "fixtures/cli_checks.hpp"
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

}  // namespace
}  // namespace formtune
