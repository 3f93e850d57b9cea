// The log CSV (docs/formats.md §4) and the identified-robot YAML: every bad-log category
// refused with file, line and column; round trips exact.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "formtune/formats/identification_log.hpp"
#include "formtune/formats/identified_robot.hpp"
#include "formtune/models/errors.hpp"

namespace formtune {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

class TempFiles : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    const auto path = (std::filesystem::temp_directory_path() /
                       ("formtune-ident-io-" + std::to_string(::getpid()) + "-" + name))
                          .string();
    std::ofstream(path) << text;
    paths_.push_back(path);
    return path;
  }
  void TearDown() override {
    for (const auto& p : paths_) std::remove(p.c_str());
  }
  std::vector<std::string> paths_;
};

std::string rows(int n, double dt = 0.02) {
  std::ostringstream s;
  for (int k = 0; k < n; ++k) s << k * dt << ",0.1,0.2,0.05,0.1\n";
  return s.str();
}

using LogReader = TempFiles;

TEST_F(LogReader, ReadsColumnsInAnyOrderWithCommentsAndExtraColumns) {
  const auto path = write("ok.csv",
                          "# a comment\nw,extra,t,u,u_ref,w_ref\n# another\n\n"
                          "0.5,x,0.0,0.25,1,2\n" +
                              std::string() +
                              "0.6,y,0.1,0.35,1,2\n0.6,y,0.2,0.35,1,2\n0.6,y,0.3,0.35,1,2\n"
                              "0.6,y,0.4,0.35,1,2\n0.6,y,0.5,0.35,1,2\n0.6,y,0.6,0.35,1,2\n"
                              "0.6,y,0.7,0.35,1,2\n0.6,y,0.8,0.35,1,2\n0.7,y,0.9,0.45,1,3\r\n");
  const IdentificationLog log = read_identification_log(path);
  ASSERT_EQ(log.size(), 10u);
  EXPECT_EQ(log.t[1], 0.1);
  EXPECT_EQ(log.w[0], 0.5);
  EXPECT_EQ(log.u[9], 0.45);
  EXPECT_EQ(log.w_ref[9], 3.0);
}

TEST_F(LogReader, RefusesEveryBadLogCategoryNamingFileLineAndColumn) {
  const std::string header = "t,u_ref,w_ref,u,w\n";
  struct Case {
    std::string name, text;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {"missing-column.csv", "t,u_ref,u,w\n" + rows(12), {"line 1", "missing column 'w_ref'"}},
      {"non-numeric.csv",
       header + rows(3) + "0.06,0.1,abc,0.05,0.1\n" + rows(8),
       {"line 5, column 3 (w_ref)", "expected a number, got 'abc'"}},
      {"empty-cell.csv",
       header + rows(3) + "0.06,0.1,0.2,,0.1\n",
       {"line 5, column 4 (u)", "expected a number"}},
      {"non-finite.csv",
       header + rows(2) + "0.04,0.1,0.2,nan,0.1\n" + rows(9),
       {"line 4, column 4 (u)", "finite"}},
      {"infinite.csv",
       header + rows(2) + "0.04,0.1,0.2,0.1,inf\n",
       {"line 4, column 5 (w)", "finite"}},
      {"non-increasing.csv",
       header + "0,0,0,0,0\n0.02,0,0,0,0\n0.02,0,0,0,0\n" + rows(10),
       {"line 4, column 1 (t)", "strictly increasing"}},
      {"decreasing.csv",
       header + "0,0,0,0,0\n0.5,0,0,0,0\n0.1,0,0,0,0\n",
       {"line 4, column 1 (t)", "strictly increasing"}},
      {"too-few.csv", header + rows(4), {"too few samples", "4 rows", "at least 10"}},
      {"short-row.csv",
       header + rows(2) + "0.04,0.1,0.2\n",
       {"line 4, column 4 (u)", "missing cell"}},
      {"duplicate.csv", "t,u_ref,w_ref,u,w,u\n" + rows(12), {"line 1, column 6", "appears twice"}},
      {"empty.csv", "# only a comment\n", {"no header row"}},
  };
  for (const auto& c : cases) {
    const auto path = write(c.name, c.text);
    try {
      read_identification_log(path);
      ADD_FAILURE() << c.name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path)) << c.name;
      for (const auto& s : c.expect) EXPECT_THAT(e.what(), HasSubstr(s)) << c.name;
    }
  }
  EXPECT_THAT([] { read_identification_log("/nonexistent/log.csv"); },
              ThrowsMessage<InputError>(HasSubstr("cannot open")));
}

TEST_F(LogReader, WriteThenReadIsExact) {
  IdentificationLog log;
  for (int k = 0; k < 20; ++k) {
    log.t.push_back(0.1 * k + 1e-13 * k);
    log.u_ref.push_back(std::sin(k) / 3.0);
    log.w_ref.push_back(-1.0 / (k + 1));
    log.u.push_back(std::exp(-k / 7.0));
    log.w.push_back(1e-300 * k);
  }
  std::ostringstream out;
  write_identification_log(out, log, {"first", "second"});
  EXPECT_THAT(out.str(), HasSubstr("# first\n# second\nt,u_ref,w_ref,u,w\n"));
  const IdentificationLog back = read_identification_log(write("round.csv", out.str()));
  EXPECT_EQ(back.t, log.t);
  EXPECT_EQ(back.u_ref, log.u_ref);
  EXPECT_EQ(back.w_ref, log.w_ref);
  EXPECT_EQ(back.u, log.u);
  EXPECT_EQ(back.w, log.w);
}

TEST_F(LogReader, CommandFilesNeedOnlyTimeAndCommands) {
  const CommandLog c =
      read_command_log(std::string(FORMTUNE_DATA_DIR) + "/mrclam-robot1-commands.csv");
  EXPECT_GT(c.size(), 30000u);
  EXPECT_EQ(c.t.front(), 0.0);
}

using RobotFile = TempFiles;

TEST_F(RobotFile, RoundTripsWithUndeterminedEntries) {
  IdentifiedRobot r;
  r.phi << 0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865;
  r.std_error = {0.001, 0.002, std::nullopt, 0.1 / 3.0, std::nullopt, 0.0};
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      r.covariance(i, j) = (i == 2 || j == 2 || i == 4 || j == 4) ? 0.0 : 1e-6 / (1 + i + j);
  r.unidentifiable = {"phi3", "phi5"};
  r.fixed = {"phi6"};
  r.files = {"a.csv", "b.csv"};
  r.method = "output-error";
  r.samples = 12002;
  const auto path = write("robot.yaml", identified_robot_yaml(r));
  const IdentifiedRobot back = read_identified_robot(path);
  EXPECT_EQ(back.phi, r.phi);
  EXPECT_EQ(back.std_error, r.std_error);
  EXPECT_EQ(back.covariance, r.covariance);
  EXPECT_EQ(back.unidentifiable, r.unidentifiable);
  EXPECT_EQ(back.fixed, r.fixed);
  EXPECT_EQ(back.files, r.files);
  EXPECT_EQ(back.method, "output-error");
  EXPECT_EQ(back.samples, 12002u);
}

TEST_F(RobotFile, PhiAloneIsARobotWithoutUncertainty) {
  // A file written by hand with the parameters only: every reader of the
  // format (scenarios, excite --robot) takes it; robust tuning needs the covariance.
  const auto path =
      write("phi-only.yaml", "phi: [0.3, 0.25, -0.01, 1.0, 0.001, 1.05]\ndelay_s: 0.1\n");
  const IdentifiedRobot r = read_identified_robot(path);
  EXPECT_EQ(r.phi(0), 0.3);
  EXPECT_FALSE(r.has_covariance);
  EXPECT_FALSE(r.std_error[0].has_value());
  EXPECT_EQ(r.delay_s, 0.1);
}

TEST_F(RobotFile, RefusesBadFilesNamingTheKey) {
  const std::string cov =
      "covariance: "
      "[[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0],[0,0,0,0,0,0]]\n";
  const std::string se = "std_error: [0, 0, 0, 0, 0, 0]\n";
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {se + cov, "phi: required key is missing"},
      {"phi: [1, 2, 3]\n" + se + cov, "phi: expected a list of 6 numbers, got a list of 3"},
      {"phi: [-1, 1, 0, 1, 0, 1]\n" + se + cov, "phi: expected phi1 > 0, got '-1'"},
      {"phi: [1, 1, x, 1, 0, 1]\n" + se + cov, "phi[2]: expected a number"},
      {"phi: [1, 1, 0, 1, 0, 1]\nstd_error: [0, 0]\n" + cov,
       "std_error: expected a list of 6 numbers"},
      {"phi: [1, 1, 0, 1, 0, 1]\nstd_error: [0, 0, -1, 0, 0, 0]\n" + cov,
       "std_error[2]: expected a standard error >= 0 or null, got '-1'"},
      {"phi: [1, 1, 0, 1, 0, 1]\n" + se + "covariance: [[1]]\n",
       "covariance: expected 6 lists of 6 numbers, got a list of 1"},
      {"phi: [1, 1, 0, 1, 0, 1]\n" + se + cov + "colour: red\n", "colour: unknown key"},
      {"phi: [1, 1, 0, 1, 0, 1]\n" + se + cov + "unidentifiable: [phi9]\n",
       "expected names phi1 .. phi6"},
      {"phi: [1, 1\n", "not valid YAML"},
  };
  int n = 0;
  for (const auto& c : cases) {
    const auto path = write("bad" + std::to_string(++n) + ".yaml", c.text);
    EXPECT_THAT([&] { read_identified_robot(path); },
                ThrowsMessage<InputError>(AllOf(HasSubstr(path), HasSubstr(c.expect))))
        << c.text;
  }
}

}  // namespace
}  // namespace formtune
