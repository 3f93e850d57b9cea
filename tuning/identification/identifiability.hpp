// Identifiability of phi (internal to formtune::identification): the information
// matrix of the free parameters with the nuisance parameters (initial and
// segment states) marginalized, and the search for parameters the data do not
// determine, structurally or practically (identification.hpp).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "formtune/models/robot.hpp"

namespace formtune::identification::detail {

// Information matrix of the free phi (nuisance states marginalized by a Schur
// complement) from the Jacobian of the normalized residuals.
struct Information {
  Eigen::MatrixXd S;       // free phi × free phi
  std::vector<int> index;  // free phi → parameter number 0..5
  double cost = 0.0;
  int residuals = 0;
  int parameters = 0;  // free phi + nuisance parameters
  // What it was computed from, for the sandwich covariance at the same point:
  // the blocks differentiated by (the free phi, then every other free block in
  // the problem's order), their sizes, the residuals and the Jacobian.
  std::vector<double*> blocks;
  std::vector<int> block_sizes;
  std::vector<double> residual_values;
  ceres::CRSMatrix jacobian;
};

// `phi` points at the six phi blocks of `problem`; those marked `constant` are left out.
// Throws RunFailure if the problem's residuals are not finite.
Information information(ceres::Problem& problem, double* phi, const std::array<bool, 6>& constant);

// What data would determine parameter i.
const char* excitation_hint(int i);

// The reason text of a barely determined parameter with 95% half-width `half`.
std::string barely_determined(int p, double half);

// Finds one parameter the data cannot determine, if any, with the reason: one
// the fit does not depend on, or one of a combination the data cannot see
// (rank deficiency); with `practical`, also the worst barely determined one.
std::optional<std::pair<int, std::string>> find_unidentifiable(const Information& info,
                                                               const Phi& phi, double s2,
                                                               double rank_tolerance,
                                                               bool practical);

}  // namespace formtune::identification::detail
