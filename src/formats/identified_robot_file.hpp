// The identified-robot file (docs/formats.md §5): written by `formtune
// identify --out` (formats/identified_robot.hpp), read by a scenario's
// `robot.phi: {from: FILE}` and `phi_model: {from: FILE}`, a controller file's
// `phi_model`, `formtune excite --robot` and a tuning file's `robust: {from:
// FILE}`. One reader for all of them, in formtune::formats because scenarios
// read it (the identification formats build on it).
//
//   # formtune identify: ...
//   phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]
//   std_error: [0.0011, 0.0009, null, 0.0012, null, 0.0010]  # null: not determined
//   covariance: [[...6...], ...6 rows...]  # rows/cols of undetermined or fixed parameters are 0
//   unidentifiable: [phi3, phi5]           # optional, default none
//   fixed: []                              # optional, default none
//   delay_s: 0.12                          # optional: command dead time [s] (>= 0)
//   source: {files: [run1.csv], method: output-error, samples: 6001, loss: none}
//
// Only phi is required: a file written by hand with the parameters alone is
// a robot without uncertainty (std_error none, covariance absent).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "formtune/models/robot.hpp"

namespace formtune {

struct IdentifiedRobot {
  Phi phi = Phi::Zero();
  /// Standard errors; none where the data did not determine the parameter.
  std::array<std::optional<double>, 6> std_error{};
  /// Covariance of phi; zero rows and columns where std_error is none or 0.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  /// Whether the file gave a covariance (robust tuning draws from it).
  bool has_covariance = false;
  std::vector<std::string> unidentifiable;  ///< parameter names
  std::vector<std::string> fixed;           ///< parameter names held by the user
  /// Command dead time [s] (>= 0): the robot acts at t on the command sent at
  /// t - delay_s. None when the file has no delay_s (no dead time modelled).
  std::optional<double> delay_s;
  std::vector<std::string> files;  ///< logs the fit used
  std::string method;              ///< "output-error" or "equation-error"
  std::string loss = "none";
  std::size_t samples = 0;
};

/// Reads an identified-robot file. Throws InputError naming the file, the key and
/// what was expected (a missing phi, a list of the wrong length, a non-finite
/// number, phi1 or phi2 <= 0, a negative standard error, an asymmetric
/// covariance or a negative variance, an unknown parameter name or key).
IdentifiedRobot read_identified_robot(const std::string& path);

}  // namespace formtune
