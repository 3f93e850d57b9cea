#include "formtune/tuning/identification/identifiability.hpp"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "formtune/models/errors.hpp"
#include "formtune/tuning/identification/identification.hpp"

namespace formtune::identification::detail {

Information information(ceres::Problem& problem, double* phi, const std::array<bool, 6>& constant) {
  Information info;
  std::vector<double*> all;
  problem.GetParameterBlocks(&all);
  std::vector<double*> blocks;
  for (int i = 0; i < 6; ++i)
    if (!constant[i]) {
      blocks.push_back(&phi[i]);
      info.index.push_back(i);
    }
  const int nphi = static_cast<int>(blocks.size());
  for (double* b : all) {
    if (b >= phi && b < phi + 6) continue;
    if (!problem.IsParameterBlockConstant(b)) blocks.push_back(b);
  }
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = true;
  ceres::CRSMatrix& J = info.jacobian;
  double cost = 0.0;
  if (!problem.Evaluate(eo, &cost, &info.residual_values, nullptr, &J) || !std::isfinite(cost))
    throw RunFailure("identify: the model's simulation is not finite at the estimate phi = [" +
                     [&] {
                       std::ostringstream s;
                       for (int i = 0; i < 6; ++i) s << (i ? ", " : "") << phi[i];
                       return s.str();
                     }() +
                     "]");
  info.cost = cost;
  info.blocks = blocks;
  for (double* b : blocks) info.block_sizes.push_back(problem.ParameterBlockSize(b));
  info.residuals = J.num_rows;
  info.parameters = J.num_cols;
  // J^T J in blocks: A (phi × phi) and B (phi × nuisance) dense, C (nuisance ×
  // nuisance) sparse — with multiple shooting C is block-banded and large.
  const int n = J.num_cols;
  const int m = n - nphi;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nphi, nphi);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nphi, m);
  std::vector<Eigen::Triplet<double>> c_entries;
  for (int r = 0; r < J.num_rows; ++r)
    for (int i = J.rows[r]; i < J.rows[r + 1]; ++i) {
      if (J.values[i] == 0.0) continue;  // e.g. the next segment's state in a measurement row
      for (int j = J.rows[r]; j < J.rows[r + 1]; ++j) {
        if (J.values[j] == 0.0) continue;
        const int ci = J.cols[i], cj = J.cols[j];
        const double v = J.values[i] * J.values[j];
        if (ci < nphi && cj < nphi)
          A(ci, cj) += v;
        else if (ci < nphi)
          B(ci, cj - nphi) += v;
        else if (cj >= nphi)
          c_entries.emplace_back(ci - nphi, cj - nphi, v);
      }
    }
  if (m == 0) {
    info.S = A;
  } else {
    Eigen::SparseMatrix<double> C(m, m);
    C.setFromTriplets(c_entries.begin(), c_entries.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(C);
    Eigen::MatrixXd X;
    if (ldlt.info() == Eigen::Success) {
      X = ldlt.solve(Eigen::MatrixXd(B.transpose()));
    }
    if (ldlt.info() != Eigen::Success || !X.allFinite())
      X = Eigen::MatrixXd(C).completeOrthogonalDecomposition().solve(
          Eigen::MatrixXd(B.transpose()));
    info.S = A - B * X;
  }
  info.S = 0.5 * (info.S + info.S.transpose());
  return info;
}

const char* excitation_hint(int i) {
  static const char* hints[6] = {"it needs changes of u (transients of the linear velocity)",
                                 "it needs changes of w (transients of the angular velocity)",
                                 "it needs turning (w != 0) while u varies",
                                 "it needs driving (u != 0) at more than one speed or turn rate",
                                 "it needs turning while driving (u w != 0)",
                                 "it needs turning (w != 0)"};
  return hints[i];
}

std::string barely_determined(int p, double half) {
  std::ostringstream why;
  why.precision(3);
  why << "the data barely determine " << kPhiNames[p] << " (95% half-width " << half
      << " exceeds both its estimate and " << kPracticalScale << "): " << excitation_hint(p);
  return why.str();
}

std::optional<std::pair<int, std::string>> find_unidentifiable(const Information& info,
                                                               const Phi& phi, double s2,
                                                               double rank_tolerance,
                                                               bool practical) {
  const int n = static_cast<int>(info.index.size());
  if (n == 0) return std::nullopt;
  const Eigen::VectorXd d = info.S.diagonal();
  const double dmax = std::max(d.maxCoeff(), 0.0);
  // A parameter the fit does not depend on at all.
  for (int i = 0; i < n; ++i)
    if (!(d(i) > 1e-14 * dmax) || dmax == 0.0) {
      const int p = info.index[i];
      return std::make_pair(
          p, std::string("the fit does not depend on ") + kPhiNames[p] + ": " + excitation_hint(p));
    }
  // A combination the data cannot see (numerical rank deficiency).
  const Eigen::VectorXd inv_sqrt = d.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd R = inv_sqrt.asDiagonal() * info.S * inv_sqrt.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(R);
  if (eig.eigenvalues()(0) < rank_tolerance * eig.eigenvalues()(n - 1)) {
    const Eigen::VectorXd v = eig.eigenvectors().col(0);
    int worst = 0;
    for (int i = 1; i < n; ++i)
      if (std::abs(v(i)) > std::abs(v(worst))) worst = i;
    std::string partners;
    for (int i = 0; i < n; ++i)
      if (i != worst && std::abs(v(i)) > 0.1)
        partners += std::string(partners.empty() ? "" : ", ") + kPhiNames[info.index[i]];
    const int p = info.index[worst];
    std::string why = std::string("the data determine only a combination of ") + kPhiNames[p] +
                      (partners.empty() ? std::string() : " and " + partners) + ": " +
                      excitation_hint(p);
    return std::make_pair(p, why);
  }
  if (!practical) return std::nullopt;
  // Practically undetermined: a 95% half-width above both |phi| and kPracticalScale.
  const Eigen::MatrixXd cov = info.S.ldlt().solve(Eigen::MatrixXd::Identity(n, n)) * s2;
  int worst = -1;
  double worst_ratio = 1.0;
  for (int i = 0; i < n; ++i) {
    const int p = info.index[i];
    const double half = 1.96 * std::sqrt(std::max(cov(i, i), 0.0));
    const double ratio = half / std::max(std::abs(phi[p]), kPracticalScale);
    if (!std::isfinite(half) || ratio > worst_ratio) {
      worst_ratio = std::isfinite(half) ? ratio : 1e300;
      worst = i;
    }
  }
  if (worst >= 0) {
    const int p = info.index[worst];
    const double half = 1.96 * std::sqrt(std::max(cov(worst, worst), 0.0));
    return std::make_pair(p, barely_determined(p, half));
  }
  return std::nullopt;
}

}  // namespace formtune::identification::detail
