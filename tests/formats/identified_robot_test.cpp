// The identified-robot YAML (formats/identified_robot.hpp): round trips with
// undetermined entries, phi alone, bad files refused naming the key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "fixtures/temp_files.hpp"
#include "formtune/formats/identified_robot.hpp"
#include "formtune/models/errors.hpp"

namespace formtune {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::TempFiles;
using ::testing::ThrowsMessage;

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
