// The identified-robot file's reader (docs/formats.md §5): a covariance must be
// one (symmetric, positive semidefinite), whatever reads it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "formtune/formats/identified_robot_file.hpp"
#include "formtune/models/errors.hpp"

namespace formtune {
namespace {

using ::testing::HasSubstr;

/// A robot file with the paper's phi and the covariance whose rows are given.
std::string robot_file(const std::string& covariance_rows) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("formtune-robot-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << "phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]\n"
                      << "covariance:\n"
                      << covariance_rows;
  return path.string();
}

std::string rows(double c01) {
  // diag(1e-4 ...) with one off-diagonal pair: positive semidefinite while
  // |c01| <= 1e-4, indefinite beyond (eigenvalues 1e-4 -+ |c01|).
  std::string text;
  for (int i = 0; i < 6; ++i) {
    text += "  - [";
    for (int j = 0; j < 6; ++j) {
      const double v = i == j ? 1e-4 : ((i == 0 && j == 1) || (i == 1 && j == 0)) ? c01 : 0.0;
      text += (j ? ", " : "") + std::to_string(v);
    }
    text += "]\n";
  }
  return text;
}

TEST(IdentifiedRobotFileTest, APositiveSemidefiniteCovarianceIsRead) {
  const std::string path = robot_file(rows(1e-4));  // singular: eigenvalue 0 is allowed
  const IdentifiedRobot robot = read_identified_robot(path);
  EXPECT_TRUE(robot.has_covariance);
  EXPECT_DOUBLE_EQ(robot.covariance(0, 1), 1e-4);
  std::filesystem::remove(path);
}

TEST(IdentifiedRobotFileTest, ASymmetricIndefiniteCovarianceIsRefused) {
  // Symmetric with a non-negative diagonal, yet eigenvalue 1e-4 - 3e-4 < 0.
  const std::string path = robot_file(rows(3e-4));
  try {
    read_identified_robot(path);
    ADD_FAILURE() << "accepted an indefinite covariance";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("covariance: expected a positive semidefinite matrix, got one "
                                    "with eigenvalue -0.0002"));
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace formtune
