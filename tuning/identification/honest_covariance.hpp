// Intervals that do not assume white residuals (internal to
// formtune::identification): the Newey–West heteroscedasticity-and-
// autocorrelation-consistent sandwich covariance of a least-squares estimate,
//   Cov = A^-1 Omega A^-1,  A = J^T J,  Omega = sum_|l|<B (1 - |l|/B) Gamma_l,
// with Gamma_l = sum_i g_i g_{i-l}^T over the per-sample scores g_i = J_i^T r_i
// (the u and w residual rows of one sample together). The Bartlett-kernel sum
// is computed as overlapping batch means of the scores (window sums over B
// samples, O(n p^2)); B is Andrews' (1991) AR(1) plug-in bandwidth
// 1.1447 (alpha n)^(1/3) on the standardized scores. Samples of different logs
// (groups) are taken as independent.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace formtune::identification::detail {

struct SandwichCovariance {
  Eigen::MatrixXd covariance;  // over the columns of `blocks`, in order
  std::vector<int> offsets;    // first column of each block
  int bandwidth = 0;           // B [samples]
};

// From the Jacobian J of the residuals r at the estimate, with respect to all
// the free parameter blocks (so that the nuisance blocks are accounted for),
// whose sizes are `block_sizes` in J's column order. Residual rows come in
// (u, w) pairs per sample, samples in time order; `group_samples` holds the
// number of samples of each independent group in row order (empty: one group).
// None if the residuals are not finite or A is singular.
std::optional<SandwichCovariance> newey_west(const ceres::CRSMatrix& J,
                                             const std::vector<double>& r,
                                             const std::vector<int>& block_sizes,
                                             const std::vector<std::size_t>& group_samples);

}  // namespace formtune::identification::detail
