#include "formtune/tuning/identification/honest_covariance.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace formtune::identification::detail {

std::optional<SandwichCovariance> newey_west(const ceres::CRSMatrix& J,
                                             const std::vector<double>& r,
                                             const std::vector<int>& block_sizes,
                                             const std::vector<std::size_t>& group_samples) {
  SandwichCovariance out;
  int p = 0;
  for (int size : block_sizes) {
    out.offsets.push_back(p);
    p += size;
  }
  if (p == 0 || p != J.num_cols) return std::nullopt;
  if (r.size() != static_cast<std::size_t>(J.num_rows) ||
      !std::all_of(r.begin(), r.end(), [](double v) { return std::isfinite(v); }))
    return std::nullopt;
  if (J.num_rows % 2 != 0 || J.num_rows < 4) return std::nullopt;
  const std::size_t n = static_cast<std::size_t>(J.num_rows / 2);
  std::vector<std::size_t> groups = group_samples;
  std::size_t total = 0;
  for (std::size_t g : groups) total += g;
  if (groups.empty() || total != n) groups = {n};

  // Scores per sample and A = J^T J.
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), p);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(p, p);
  for (int row = 0; row < J.num_rows; ++row) {
    const std::size_t i = static_cast<std::size_t>(row / 2);
    for (int a = J.rows[row]; a < J.rows[row + 1]; ++a) {
      g(static_cast<Eigen::Index>(i), J.cols[a]) += J.values[a] * r[row];
      for (int b = J.rows[row]; b < J.rows[row + 1]; ++b)
        A(J.cols[a], J.cols[b]) += J.values[a] * J.values[b];
    }
  }

  // Andrews' AR(1) plug-in bandwidth for the Bartlett kernel on the standardized scores.
  double num = 0.0, den = 0.0;
  std::size_t shortest = n;
  for (std::size_t s : groups) shortest = std::min(shortest, s);
  for (int c = 0; c < p; ++c) {
    double xx = 0.0, xy = 0.0, sd = 0.0;
    std::size_t start = 0;
    for (std::size_t s : groups) {
      for (std::size_t i = start + 1; i < start + s; ++i) {
        xx += g(i - 1, c) * g(i - 1, c);
        xy += g(i, c) * g(i - 1, c);
      }
      start += s;
    }
    if (!(xx > 0.0)) continue;
    const double rho = std::clamp(xy / xx, -0.99, 0.99);
    start = 0;
    double count = 0.0;
    for (std::size_t s : groups) {
      for (std::size_t i = start + 1; i < start + s; ++i) {
        const double e = g(i, c) - rho * g(i - 1, c);
        sd += e * e;
        count += 1.0;
      }
      start += s;
    }
    const double sigma2 = sd / std::max(count, 1.0) / (xx / std::max(count, 1.0));  // standardized
    const double s4 = sigma2 * sigma2;
    num += 4.0 * rho * rho * s4 / (std::pow(1.0 - rho, 6) * std::pow(1.0 + rho, 2));
    den += s4 / std::pow(1.0 - rho, 4);
  }
  const double alpha = den > 0.0 ? num / den : 0.0;
  int B = static_cast<int>(std::ceil(1.1447 * std::cbrt(alpha * static_cast<double>(n))));
  B = std::clamp(B, 1, static_cast<int>(std::max<std::size_t>(1, shortest / 3)));
  out.bandwidth = B;

  // Omega by overlapping batch means, per group.
  Eigen::MatrixXd omega = Eigen::MatrixXd::Zero(p, p);
  std::size_t start = 0;
  for (std::size_t s : groups) {
    const std::size_t b = std::min<std::size_t>(static_cast<std::size_t>(B), s);
    Eigen::RowVectorXd window = Eigen::RowVectorXd::Zero(p);
    for (std::size_t i = 0; i < b; ++i) window += g.row(start + i);
    Eigen::MatrixXd sum = window.transpose() * window;
    for (std::size_t t = 1; t + b <= s; ++t) {
      window += g.row(start + t + b - 1) - g.row(start + t - 1);
      sum.noalias() += window.transpose() * window;
    }
    const double windows = static_cast<double>(s - b + 1);
    omega += sum * (static_cast<double>(s) / (windows * static_cast<double>(b)));
    start += s;
  }
  Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
  if (ldlt.info() != Eigen::Success ||
      !(ldlt.vectorD().minCoeff() > 1e-14 * ldlt.vectorD().maxCoeff()))
    return std::nullopt;
  const Eigen::MatrixXd Ainv = ldlt.solve(Eigen::MatrixXd::Identity(p, p));
  out.covariance = Ainv * omega * Ainv;
  out.covariance = 0.5 * (out.covariance + out.covariance.transpose());
  if (!out.covariance.allFinite()) return std::nullopt;
  return out;
}

}  // namespace formtune::identification::detail
