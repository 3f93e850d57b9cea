// The equation-error fit (identification.hpp): the regressor of docs/model.md §1.2
//   u_ref = phi1 udot - phi3 w^2 + phi4 u,   w_ref = phi2 wdot + phi5 u w + phi6 w
// with u, w, udot, wdot from Savitzky–Golay fits, linear in phi.
#include <algorithm>
#include <cmath>

#include "formtune/tuning/identification/identifier.hpp"

namespace formtune::identification::detail {
namespace {

// The regressor rows of every log: the samples whose derivative window is free
// of command jumps and gaps. `commands`, if given, holds each log with its
// commands delayed by the model's dead time (delay_commands); the velocities
// are the prepared logs' own.
RegressorRows regressor_rows(const std::vector<PreparedLog>& prepared,
                             const IdentificationSettings& options,
                             const std::vector<IdentificationLog>* commands) {
  RegressorRows rows;
  const double h = options.derivative.half_window_s;
  for (std::size_t e = 0; e < prepared.size(); ++e) {
    const PreparedLog& p = prepared[e];
    const IdentificationLog& log = commands ? (*commands)[e] : *p.log;
    const std::size_t n = log.size();
    // The polynomial fits assume smooth velocities; across a jump of the held
    // command udot (or wdot) jumps, and the fit smears it. Rows whose window
    // holds a command change larger than 2% of that command's range are left
    // out (unless that would leave too few); slowly varying commands stay in.
    auto range = [](const std::vector<double>& v) {
      const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      return *hi - *lo;
    };
    const double tol_u = 0.02 * range(log.u_ref), tol_w = 0.02 * range(log.w_ref);
    std::vector<char> smooth(n, 1);
    std::size_t lo = 0, hi = 0;
    for (std::size_t k = 0; k < n; ++k) {
      while (log.t[k] - log.t[lo] > h) ++lo;
      if (hi < k) hi = k;
      while (hi + 1 < n && log.t[hi + 1] - log.t[k] <= h) ++hi;
      // Commands held from t_j to t_j+1: those of rows lo-1 .. hi act in the window.
      const std::size_t a = lo > 0 ? lo - 1 : 0;
      for (std::size_t j = a; j < hi && smooth[k]; ++j)
        if (std::abs(log.u_ref[j + 1] - log.u_ref[j]) > tol_u ||
            std::abs(log.w_ref[j + 1] - log.w_ref[j]) > tol_w)
          smooth[k] = 0;
    }
    const std::size_t kept = static_cast<std::size_t>(std::count(smooth.begin(), smooth.end(), 1));
    // Where the commands are (nearly) constant over the window they are used
    // as they are; if too few such rows remain, every row is used and the
    // commands are smoothed by the same filter as the velocities, so the two
    // sides of the regression see the same smoothing.
    SmoothedSignal ur{log.u_ref, {}}, wr{log.w_ref, {}};
    if (kept < n / 5) {
      std::fill(smooth.begin(), smooth.end(), 1);
      ur = savitzky_golay(log.t, log.u_ref, options.derivative);
      wr = savitzky_golay(log.t, log.w_ref, options.derivative);
    }
    for (std::size_t k = 0; k < n; ++k) {
      // Skip samples next to a gap in the log: their fit is not a local one.
      const bool left = k > 0 && log.t[k] - log.t[k - 1] <= h;
      const bool right = k + 1 < n && log.t[k + 1] - log.t[k] <= h;
      if (!(left && right) || !smooth[k]) continue;
      const double u = p.u_s.value[k], w = p.w_s.value[k];
      rows.ud.push_back(p.u_s.derivative[k]);
      rows.w2.push_back(w * w);
      rows.u.push_back(u);
      rows.ur.push_back(ur.value[k]);
      rows.wd.push_back(p.w_s.derivative[k]);
      rows.uw.push_back(u * w);
      rows.w.push_back(w);
      rows.wr.push_back(wr.value[k]);
    }
  }
  // As the start of output error, ~20000 rows are plenty (the estimate is only
  // a starting point); the equation-error method itself uses every row.
  if (options.method == Method::kOutputError && rows.size() > 40000) {
    const std::size_t stride = rows.size() / 20000;
    RegressorRows thin;
    for (std::size_t k = 0; k < rows.size(); k += stride) {
      thin.ud.push_back(rows.ud[k]);
      thin.w2.push_back(rows.w2[k]);
      thin.u.push_back(rows.u[k]);
      thin.ur.push_back(rows.ur[k]);
      thin.wd.push_back(rows.wd[k]);
      thin.uw.push_back(rows.uw[k]);
      thin.w.push_back(rows.w[k]);
      thin.wr.push_back(rows.wr[k]);
    }
    rows = std::move(thin);
  }
  return rows;
}

}  // namespace

void Identifier::equation_error() {
  if (delay_model_ && delay_ > 0.0) {
    std::vector<IdentificationLog> delayed;
    for (const auto& p : prepared_) delayed.push_back(delay_commands(*p.log, delay_));
    rows_ = regressor_rows(prepared_, options_, &delayed);
  } else {
    rows_ = regressor_rows(prepared_, options_, nullptr);
  }
  if (rows_.size() < 4) {
    // Too sparse for a local derivative anywhere: keep the start values.
    rows_ = RegressorRows{};
    ee_rows_ = 0;
    return;
  }
  ee_rows_ = rows_.size();
  // Pass 1 plain least squares with unit weights; pass 2 with weights (and the
  // robust loss) from the robust scale of the pass-1 residuals.
  Weights wt;
  for (int pass = 0; pass < 2; ++pass) {
    auto problem = equation_error_problem(wt, pass == 0 ? Loss::kNone : options_.loss);
    solve(*problem, pass == 0 ? "equation error (unweighted)" : "equation error (weighted)",
          /*dense=*/true);
    // Residual scales of the equation errors for the next pass.
    const RegressorRows& rows = rows_;
    std::vector<double> ru(rows.size()), rw(rows.size());
    for (std::size_t k = 0; k < rows.size(); ++k) {
      ru[k] = phi_[0] * rows.ud[k] - phi_[2] * rows.w2[k] + phi_[3] * rows.u[k] - rows.ur[k];
      rw[k] = phi_[1] * rows.wd[k] + phi_[4] * rows.uw[k] + phi_[5] * rows.w[k] - rows.wr[k];
    }
    wt = Weights{1.0 / robust_sigma(ru), 1.0 / robust_sigma(rw)};
    ee_weights_ = wt;
    if (stopped()) break;
  }
}

std::unique_ptr<ceres::Problem> Identifier::equation_error_problem(const Weights& wt, Loss loss) {
  auto problem = std::make_unique<ceres::Problem>(problem_options());
  add_phi_blocks(*problem);
  const std::size_t chunk = 2000;
  for (std::size_t a = 0; a < rows_.size(); a += chunk) {
    auto* f =
        new EquationErrorChunk{&rows_, a, std::min(rows_.size(), a + chunk), wt, loss, scale_};
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<EquationErrorChunk, ceres::DYNAMIC, 1, 1, 1, 1, 1, 1>(
            f, f->residuals()),
        nullptr, phi_ptrs());
  }
  return problem;
}

}  // namespace formtune::identification::detail
