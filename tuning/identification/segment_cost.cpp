#include "formtune/tuning/identification/segment_cost.hpp"

#include <array>
#include <cmath>

namespace formtune::identification::detail {
namespace {

constexpr int kDirections = 8;  // phi1..phi6, then the start state (u, w)
using Row = std::array<double, kDirections>;

// d(state)/d(phi, s): one row per state component.
struct Sensitivity {
  Row u{}, w{};
};

// The robustified residual and its slope d rho-root / d r (robust_statistics.hpp).
// The value comes from the double code (a Jet divides through a reciprocal, so
// its value would differ in the last bit).
double robustify_with_slope(double r, Loss loss, double c, double& slope) {
  slope = loss == Loss::kNone ? 1.0 : robustify(ceres::Jet<double, 1>(r, 0), loss, c).v[0];
  return robustify(r, loss, c);
}

// The velocity dynamics of docs/model.md §1 at (u, w), as velocity_dynamics
// computes it (same expressions, same rounding), and its derivative along the
// sensitivity dx: dk = (df/dx) dx + df/dphi.
struct Dynamics {
  const double* phi;          // phi1..phi6
  double inv_phi1, inv_phi2;  // for the derivatives only
  double u_ref, w_ref;

  template <bool kSensitivity>
  void evaluate(double u, double w, const Sensitivity& dx, double& ku, double& kw,
                Sensitivity& dk) const {
    ku = (phi[2] * w * w - phi[3] * u + u_ref) / phi[0];
    kw = (-phi[4] * u * w - phi[5] * w + w_ref) / phi[1];
    if constexpr (!kSensitivity) return;
    const double uu = -phi[3] * inv_phi1, uw = 2.0 * phi[2] * w * inv_phi1;
    const double wu = -phi[4] * w * inv_phi2, ww = (-phi[4] * u - phi[5]) * inv_phi2;
    for (int j = 0; j < kDirections; ++j) {
      dk.u[j] = uu * dx.u[j] + uw * dx.w[j];
      dk.w[j] = wu * dx.u[j] + ww * dx.w[j];
    }
    dk.u[0] -= ku * inv_phi1;
    dk.u[2] += w * w * inv_phi1;
    dk.u[3] -= u * inv_phi1;
    dk.w[1] -= kw * inv_phi2;
    dk.w[4] -= u * w * inv_phi2;
    dk.w[5] -= w * inv_phi2;
  }
};

// x + c k and its sensitivity.
template <bool kSensitivity>
void advance(double u, double w, const Sensitivity& s, double c, double ku, double kw,
             const Sensitivity& dk, double& u_out, double& w_out, Sensitivity& s_out) {
  u_out = u + c * ku;
  w_out = w + c * kw;
  if constexpr (!kSensitivity) return;
  for (int j = 0; j < kDirections; ++j) {
    s_out.u[j] = s.u[j] + c * dk.u[j];
    s_out.w[j] = s.w[j] + c * dk.w[j];
  }
}

// One log interval of rk4_interval (log_integrator.hpp), with the sensitivity
// when kSensitivity (a cost-only evaluation does not need it).
template <bool kSensitivity>
void rk4_interval_with_sensitivity(const Dynamics& f, double& u, double& w, Sensitivity& s,
                                   double dt_s, int substeps) {
  const double h = dt_s / double(substeps);
  Sensitivity d1, d2, d3, d4, s2, s3, s4;
  double k1u, k1w, k2u, k2w, k3u, k3w, k4u, k4w, u2, w2, u3, w3, u4, w4;
  for (int i = 0; i < substeps; ++i) {
    f.evaluate<kSensitivity>(u, w, s, k1u, k1w, d1);
    advance<kSensitivity>(u, w, s, 0.5 * h, k1u, k1w, d1, u2, w2, s2);
    f.evaluate<kSensitivity>(u2, w2, s2, k2u, k2w, d2);
    advance<kSensitivity>(u, w, s, 0.5 * h, k2u, k2w, d2, u3, w3, s3);
    f.evaluate<kSensitivity>(u3, w3, s3, k3u, k3w, d3);
    advance<kSensitivity>(u, w, s, h, k3u, k3w, d3, u4, w4, s4);
    f.evaluate<kSensitivity>(u4, w4, s4, k4u, k4w, d4);
    const double c = h / 6.0;
    u += c * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
    w += c * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
    if constexpr (!kSensitivity) continue;
    for (int j = 0; j < kDirections; ++j) {
      s.u[j] += c * (d1.u[j] + 2.0 * d2.u[j] + 2.0 * d3.u[j] + d4.u[j]);
      s.w[j] += c * (d1.w[j] + 2.0 * d2.w[j] + 2.0 * d3.w[j] + d4.w[j]);
    }
  }
}

// One residual row: its value, and d/d(phi, s) = slope × weight × the sensitivity row.
void write_row(double value, const Row& sensitivity, double scale, std::size_t row,
               double** jacobians, double* residuals) {
  residuals[row] = value;
  if (!jacobians) return;
  for (int i = 0; i < 6; ++i)
    if (jacobians[i]) jacobians[i][row] = scale * sensitivity[i];
  if (jacobians[6]) {
    jacobians[6][2 * row] = scale * sensitivity[6];
    jacobians[6][2 * row + 1] = scale * sensitivity[7];
  }
}

}  // namespace

SegmentCost::SegmentCost(const PreparedLog& log, std::size_t a, std::size_t b,
                         const Weights& weights, Loss loss, double loss_scale,
                         double continuity_weight)
    : log_(&log),
      a_(a),
      b_(b),
      weights_(weights),
      loss_(loss),
      loss_scale_(loss_scale),
      continuity_weight_(continuity_weight) {
  set_num_residuals(static_cast<int>(2 * (b - a) + 2));
  for (int i = 0; i < 6; ++i) mutable_parameter_block_sizes()->push_back(1);
  mutable_parameter_block_sizes()->push_back(2);                               // s
  if (continuity_weight > 0.0) mutable_parameter_block_sizes()->push_back(2);  // next
}

bool SegmentCost::Evaluate(double const* const* parameters, double* residuals,
                           double** jacobians) const {
  const IdentificationLog& log = *log_->log;
  const double phi[6] = {parameters[0][0], parameters[1][0], parameters[2][0],
                         parameters[3][0], parameters[4][0], parameters[5][0]};
  double u = parameters[6][0], w = parameters[6][1];
  Sensitivity s;
  s.u[6] = 1.0;
  s.w[7] = 1.0;
  Dynamics f{phi, 1.0 / phi[0], 1.0 / phi[1], 0.0, 0.0};
  const std::size_t n = static_cast<std::size_t>(num_residuals());
  auto measurement = [&](std::size_t k, std::size_t row) {
    double slope = 1.0;
    const double ru = robustify_with_slope((u - log.u[k]) * weights_.u, loss_, loss_scale_, slope);
    write_row(ru, s.u, slope * weights_.u, row, jacobians, residuals);
    const double rw = robustify_with_slope((w - log.w[k]) * weights_.w, loss_, loss_scale_, slope);
    write_row(rw, s.w, slope * weights_.w, row + 1, jacobians, residuals);
  };
  std::size_t row = 0;
  for (std::size_t k = a_; k < b_; ++k, row += 2) {
    measurement(k, row);
    f.u_ref = log.u_ref[k];
    f.w_ref = log.w_ref[k];
    if (jacobians)
      rk4_interval_with_sensitivity<true>(f, u, w, s, log_->dt[k], log_->substeps[k]);
    else
      rk4_interval_with_sensitivity<false>(f, u, w, s, log_->dt[k], log_->substeps[k]);
  }
  if (continuity_weight_ > 0.0) {
    const double* next = parameters[7];
    const double cu = weights_.u * continuity_weight_, cw = weights_.w * continuity_weight_;
    write_row((u - next[0]) * cu, s.u, cu, row, jacobians, residuals);
    write_row((w - next[1]) * cw, s.w, cw, row + 1, jacobians, residuals);
    if (jacobians && jacobians[7]) {
      for (std::size_t i = 0; i < 2 * n; ++i) jacobians[7][i] = 0.0;
      jacobians[7][2 * row] = -cu;
      jacobians[7][2 * (row + 1) + 1] = -cw;
    }
  } else {
    measurement(b_, row);
  }
  return all_finite(residuals, n);
}

}  // namespace formtune::identification::detail
