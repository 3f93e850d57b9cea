// `formtune excite` and `formtune identify` end to end: exit status, messages,
// JSON, the identified-robot file, determinism, replay of the MR.CLAM commands.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fixtures/cli_prelude.hpp"
#include "cli_helpers.hpp"
#include "fixtures/cli_checks.hpp"
#include "fixtures/test_files.hpp"
#include "fixtures/test_scenarios.hpp"
#include "formtune/formats/identified_robot.hpp"

namespace {

using formtune::testing::ProgramRun;
using ::testing::HasSubstr;

std::string temp(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("formtune-ident-cli-" + std::to_string(::getpid()) + "-" + name))
      .string();
}

/// `formtune ARGS` through the tests' one runner (tests/cli_helpers.hpp): a
/// crash reports 128 + the signal, never a status a test expects.
ProgramRun run(const std::string& args) { return formtune::testing::run_formtune(args); }

TEST(IdentifyCli, ExciteIdentifyJsonAndRobotFile) {
  const std::string log = temp("fit.csv"), val = temp("val.csv"), robot = temp("robot.yaml");
  ASSERT_EQ(run("excite --phi 0.3,0.25,-0.01,0.95,0.02,1.05 --noise-u 0.01 --noise-w 0.01 --seed 9 "
                "--out " +
                log)
                .exit_status,
            0);
  ASSERT_EQ(run("excite --phi 0.3,0.25,-0.01,0.95,0.02,1.05 --signal chirp --duration 60 --noise-u "
                "0.01 --noise-w 0.01 --seed 10 --out " +
                val)
                .exit_status,
            0);
  const ProgramRun r = run("identify " + log + " --validate " + val + " --json --out " + robot);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const std::array<double, 6> truth = {0.3, 0.25, -0.01, 0.95, 0.02, 1.05};
  for (int i : {0, 1, 3, 5}) EXPECT_NEAR(j["phi"][i].get<double>(), truth[i], 0.03 * truth[i]);
  EXPECT_EQ(j["method"], "output-error");
  EXPECT_EQ(j["samples"], 6001);
  EXPECT_EQ(j["ci95"].size(), 6u);
  EXPECT_EQ(j["correlation"][0][0], 1.0);
  EXPECT_TRUE(j["unidentifiable"].empty());
  EXPECT_LT(j["fit"]["w_nrmse"].get<double>(), 10.0);
  EXPECT_LT(j["validation"]["u_nrmse"].get<double>(), 10.0);
  EXPECT_FALSE(j["interrupted"].get<bool>());
  const formtune::IdentifiedRobot file = formtune::read_identified_robot(robot);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(file.phi[i], j["phi"][i].get<double>());
    EXPECT_EQ(*file.std_error[i], j["std_error"][i].get<double>());
  }
  EXPECT_EQ(file.samples, 6001u);
  EXPECT_EQ(file.files, std::vector<std::string>{log});
  // The identified robot drives excite.
  EXPECT_EQ(run("excite --robot " + robot + " --duration 5").exit_status, 0);
  // Human output.
  const ProgramRun t = run("identify " + log + " --method equation-error --fix phi3=-0.01");
  ASSERT_EQ(t.exit_status, 0) << t.err;
  EXPECT_THAT(t.out, HasSubstr("equation-error"));
  EXPECT_THAT(t.out, HasSubstr("fixed"));
  EXPECT_THAT(t.out, HasSubstr("correlation"));
  for (const auto& p : {log, val, robot}) std::remove(p.c_str());
}

TEST(IdentifyCli, UnexcitedLogNamesTheUnidentifiableParametersAndPrintsNoNaN) {
  const std::string log = temp("straight.csv");
  ASSERT_EQ(run("excite --signal steps --hold 1000 --noise-u 0.01 --noise-w 0.01 --out " + log)
                .exit_status,
            0);
  const ProgramRun r = run("identify " + log + " --json");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr("NaN")));
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr("nan")));
  const auto j = nlohmann::json::parse(r.out);
  const auto names = j["unidentifiable"].get<std::vector<std::string>>();
  EXPECT_THAT(names, ::testing::IsSupersetOf({"phi3", "phi5"}));
  EXPECT_TRUE(j["std_error"][2].is_null());
  EXPECT_TRUE(j["ci95"][4].is_null());
  EXPECT_FALSE(j["std_error"][3].is_null());
  EXPECT_THAT(j["reasons"]["phi3"].get<std::string>(), HasSubstr("turning"));
  const ProgramRun h = run("identify " + log);
  EXPECT_THAT(h.out, HasSubstr("unidentifiable"));
  std::remove(log.c_str());
}

TEST(IdentifyCli, ReplaysTheMrclamCommandsAndIdentifiesFromThem) {
  const std::string log = temp("mrclam.csv");
  const ProgramRun e =
      run("excite --replay " + std::string(FORMTUNE_DATA_DIR) +
          "/mrclam-robot1-commands.csv --duration 200 --noise-u 0.01 --noise-w 0.01 --out " + log);
  ASSERT_EQ(e.exit_status, 0) << e.err;
  const ProgramRun r = run("identify " + log + " --json");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["phi"][1].get<double>(), 0.2937, 0.03 * 0.2937);
  EXPECT_NEAR(j["phi"][5].get<double>(), 0.9865, 0.03 * 0.9865);
  std::remove(log.c_str());
}

TEST(IdentifyCli, RefusesEveryBadLogCategoryWithExitTwo) {
  const std::string header = "t,u_ref,w_ref,u,w\n";
  std::string good;
  for (int k = 0; k < 12; ++k) good += std::to_string(0.02 * k) + ",0.1,0.2,0.05,0.1\n";
  struct Case {
    std::string name, text, expect;
  };
  const std::vector<Case> cases = {
      {"missing.csv", "t,u_ref,u,w\n" + good,
       "line 1: missing column 'w_ref' in the header: expected the columns t, u_ref, w_ref, u, w "
       "(in any order, others ignored), got 4 columns: t, u_ref, u, w"},
      {"text.csv", header + "0,0.1,0.2,0.05,0.1\n0.02,0.1,0.2,fast,0.1\n" + good,
       "line 3, column 4 (u): expected a number, got 'fast'"},
      {"nan.csv", header + "0,0.1,0.2,0.05,nan\n" + good,
       "line 2, column 5 (w): expected a finite number"},
      {"time.csv", header + "1,0.1,0.2,0.05,0.1\n" + good,
       "line 3, column 1 (t): time must be strictly increasing"},
      {"few.csv", header + "0,0,0,0,0\n1,0,0,0,0\n",
       "line 4, column 1: too few samples: 2 rows, need at least 10"},
  };
  for (const auto& c : cases) {
    const std::string path = temp(c.name);
    std::ofstream(path) << c.text;
    const ProgramRun r = run("identify " + path);
    EXPECT_EQ(r.exit_status, 2) << c.name;
    EXPECT_THAT(r.err, HasSubstr(path + ": " + c.expect)) << c.name;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    // A bad validation log is refused the same way.
    const ProgramRun v = run("identify " + path + " --validate " + path);
    EXPECT_EQ(v.exit_status, 2);
    std::remove(path.c_str());
  }
  const ProgramRun none = run("identify /nonexistent.csv");
  EXPECT_EQ(none.exit_status, 2);
  EXPECT_THAT(none.err, HasSubstr("cannot open"));
  const ProgramRun fix = run("identify x.csv --fix phi7=1");
  EXPECT_EQ(fix.exit_status, 2);
}

TEST(IdentifyCli, ReportWritesMarkdownFiguresAndTheJson) {
  const std::string log = temp("rep-fit.csv"), val = temp("rep-val.csv"), dir = temp("report");
  std::filesystem::remove_all(dir);
  ASSERT_EQ(
      run("excite --duration 15 --noise-u 0.01 --noise-w 0.01 --seed 21 --out " + log).exit_status,
      0);
  ASSERT_EQ(
      run("excite --signal chirp --duration 10 --noise-u 0.01 --noise-w 0.01 --seed 22 --out " +
          val)
          .exit_status,
      0);
  const ProgramRun r = run("identify " + log + " --validate " + val + " --report " + dir);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("wrote " + dir + "/report.md"));
  const std::string md = formtune::testing::read_text(dir + "/report.md");
  EXPECT_THAT(md, HasSubstr("Generated by `formtune identify " + log + " --validate " + val +
                            " --report " + dir + "`"));
  const std::string stem = std::filesystem::path(log).stem().string();
  for (const std::string& fig : {"fit-1-" + stem, std::string("fit-residuals"),
                                 "validation-1-" + std::filesystem::path(val).stem().string(),
                                 std::string("validation-residuals")}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/figures/" + fig + ".svg")) << fig;
    EXPECT_TRUE(std::filesystem::exists(dir + "/figures/" + fig + ".png")) << fig;
    EXPECT_THAT(md, HasSubstr("figures/" + fig + ".svg")) << fig;
  }
  // --json prints the object the report keeps.
  const ProgramRun j = run("identify " + log + " --validate " + val + " --json --report " + dir);
  ASSERT_EQ(j.exit_status, 0) << j.err;
  EXPECT_EQ(nlohmann::json::parse(j.out),
            nlohmann::json::parse(formtune::testing::read_text(dir + "/identification.json")));
  // A report directory that cannot be made: exit 2, named.
  const ProgramRun bad = run("identify " + log + " --report " + log + "/sub");
  EXPECT_EQ(bad.exit_status, 2);
  EXPECT_THAT(bad.err, HasSubstr(log + "/sub: cannot create the directory"));
  std::filesystem::remove_all(dir);
  std::remove(log.c_str());
  std::remove(val.c_str());
}

}  // namespace

namespace {

TEST(LogFromPosesCli, ModelPosesThroughFromPosesAndDelayAutoRecoverPhiAndTheDelay) {
  // The judged pipeline: a model-made pose log with a hidden phi and dead time,
  // through `log from-poses` and `identify --delay auto`.
  const std::string log = temp("vel.csv"), poses = temp("poses.csv"), made = temp("from-poses.csv"),
                    robot = temp("robot-delay.yaml");
  ASSERT_EQ(
      run("excite --phi pioneer3dx-laser --delay 0.15 --seed 12 --noise-u 0.01 --noise-w 0.01 "
          "--poses-out " +
          poses + " --pose-noise-xy 0.001 --pose-noise-psi 0.002 --out " + log)
          .exit_status,
      0);
  const ProgramRun f = run("log from-poses " + poses + " --commands " + log + " --out " + made);
  ASSERT_EQ(f.exit_status, 0) << f.err;
  EXPECT_THAT(f.out, HasSubstr("1 segment"));
  EXPECT_THAT(f.out, HasSubstr("lateral velocity"));
  EXPECT_THAT(formtune::testing::read_text(made), HasSubstr("t,u_ref,w_ref,u,w,segment"));
  const ProgramRun r = run("identify " + made + " --delay auto --json --out " + robot);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const std::array<double, 6> truth = {0.2604, 0.2509, -0.000499, 0.9965, 0.00263, 1.0768};
  for (int i : {0, 1, 3, 5}) EXPECT_NEAR(j["phi"][i].get<double>(), truth[i], 0.01 * truth[i]) << i;
  EXPECT_NEAR(j["delay_s"].get<double>(), 0.15, 0.005);
  EXPECT_TRUE(j["delay"]["estimated"].get<bool>());
  EXPECT_EQ(j["honest"]["method"], "newey-west");
  EXPECT_TRUE(j["adequacy"].contains("white"));
  EXPECT_TRUE(j["fit"]["logs"][0]["adequacy"].contains("ljung_box"));
  // The robot file carries the dead time, and excite uses it.
  const formtune::IdentifiedRobot file = formtune::read_identified_robot(robot);
  ASSERT_TRUE(file.delay_s.has_value());
  EXPECT_EQ(*file.delay_s, j["delay_s"].get<double>());
  const ProgramRun e = run("excite --robot " + robot + " --duration 2");
  ASSERT_EQ(e.exit_status, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("command dead time"));
  for (const auto& p : {log, poses, made, robot}) std::remove(p.c_str());
}

TEST(IdentifyCli, WhiteNoiseLogsAreWhiteAndRangesSplitOneLogIntoFitAndValidation) {
  const std::string log = temp("white.csv");
  ASSERT_EQ(
      run("excite --phi paper --noise-u 0.01 --noise-w 0.01 --seed 3 --out " + log).exit_status, 0);
  const ProgramRun r = run("identify " + log + " --validate " + log +
                           " --fit-range 0:80 --validate-range 80: --json");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["samples"], 4000);
  EXPECT_EQ(j["validation"]["samples"], 2001);
  EXPECT_TRUE(j["adequacy"]["white"].get<bool>());
  EXPECT_TRUE(j["validation"]["adequacy"]["white"].get<bool>());
  EXPECT_TRUE(j["delay_s"].is_null());
  const ProgramRun t = run("identify " + log);
  EXPECT_THAT(t.out, HasSubstr("adequacy: residuals white"));
  EXPECT_THAT(t.out, ::testing::Not(HasSubstr("newey-west 95% interval")));
  EXPECT_EQ(run("identify " + log + " --fit-range 200:300").exit_status, 2);
  EXPECT_EQ(run("identify " + log + " --fit-range 5").exit_status, 2);
  EXPECT_EQ(run("identify " + log + " --delay soon").exit_status, 2);
  EXPECT_EQ(run("identify " + log + " --delay auto --method equation-error").exit_status, 2);
  std::remove(log.c_str());
}

TEST(IdentifyCli, TheRealMrclamLogHasADeadTimeAndResidualsThatAreNotWhite) {
  const std::string data = std::string(FORMTUNE_DATA_DIR) + "/mrclam-real-fit.csv";
  const ProgramRun r = run("identify " + data + " --validate " + data +
                           " --fit-range 0:400 --validate-range 400: --delay auto");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("delay_s"));
  EXPECT_THAT(r.out, HasSubstr("residuals NOT white"));
  EXPECT_THAT(r.out, HasSubstr("newey-west 95% interval"));
  EXPECT_THAT(r.out, HasSubstr("the white-noise intervals are too narrow"));
}

}  // namespace

// A log row longer than its header, through `formtune identify`.
namespace formtune {
namespace {

using namespace formtune::cli_test;  // fixtures/cli_prelude.hpp

TEST(Csv, ARowLongerThanTheHeaderIsRefused) {
  const fs::path dir = fresh_dir("csv");
  std::string log = "t,u_ref,w_ref,u,w\n";
  for (int k = 0; k < 40; ++k)
    log += std::to_string(0.1 * k) + ",0.1,0.1,0.1,0.1" + (k == 7 ? ",9" : "") + "\n";
  write_file(dir / "extra.csv", log);
  const std::string args = "identify " + q(dir / "extra.csv");
  expect_refused(run_formtune(args, dir), args,
                 "extra.csv: line 9: expected 5 cells (as in the header), got 6");
}

}  // namespace
}  // namespace formtune
