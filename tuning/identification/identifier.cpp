#include "formtune/tuning/identification/identifier.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

namespace formtune::identification::detail {
namespace {

class Monitor : public ceres::IterationCallback {
 public:
  Monitor(const IdentifyOptions& o, std::string stage, Clock::time_point start, bool& interrupted)
      : options_(o), stage_(std::move(stage)), start_(start), interrupted_(interrupted) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (options_.progress)
      options_.progress({stage_, s.iteration, s.cost,
                         std::chrono::duration<double>(Clock::now() - start_).count()});
    if (options_.stop && options_.stop->load()) {
      interrupted_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const IdentifyOptions& options_;
  std::string stage_;
  Clock::time_point start_;
  bool& interrupted_;
};

}  // namespace

Identifier::Identifier(const std::vector<IdentificationLog>& logs,
                       const IdentificationSettings& options, const IdentifyOptions& run)
    : options_(options), run_(run), start_(Clock::now()) {
  threads_ = options.num_threads > 0 ? options.num_threads
                                     : std::max(1u, std::thread::hardware_concurrency());
  scale_ = options.loss_scale > 0.0 ? options.loss_scale : default_loss_scale(options.loss);
  for (const auto& log : logs) {
    PreparedLog p(log);
    p.smooth(options.derivative);
    prepared_.push_back(std::move(p));
  }
  for (int i = 0; i < 6; ++i)
    phi_[i] = options.fixed[i] ? *options.fixed[i] : options.initial_guess[i];
  delay_model_ = options.delay_s.has_value() || options.estimate_delay;
  delay_free_ = options.estimate_delay;
  delay_ = options.delay_s.value_or(0.0);
  // Noise estimates before any model is fitted.
  std::vector<double> eu, ew;
  for (const auto& log : logs) {
    interpolation_noise(log.t, log.u, eu);
    interpolation_noise(log.t, log.w, ew);
  }
  noise_u_ = robust_sigma(eu);
  noise_w_ = robust_sigma(ew);
}

bool Identifier::plausible() const {
  if (!last_converged_) return false;
  for (int c = 0; c < 2; ++c) {
    const int inertia = c, coupling = c == 0 ? 2 : 4, damping = c == 0 ? 3 : 5;
    const double tau = phi_[inertia] / phi_[damping];
    if (!(phi_[damping] > 0.0 && tau >= 1e-3 && tau <= 100.0 && std::abs(phi_[coupling]) < 10.0 &&
          phi_[inertia] > 1e-3))
      return false;
  }
  return true;
}

void Identifier::sanitize_start() {
  for (int c = 0; c < 2; ++c) {
    const int inertia = c, coupling = c == 0 ? 2 : 4, damping = c == 0 ? 3 : 5;
    const double tau = phi_[inertia] / phi_[damping];
    if (phi_[damping] > 0.0 && tau >= 1e-3 && tau <= 100.0 && std::abs(phi_[coupling]) < 10.0)
      continue;
    for (int i : {inertia, coupling, damping})
      if (!options_.fixed[i]) phi_[i] = options_.initial_guess[i];
  }
}

void Identifier::solve(ceres::Problem& problem, const std::string& stage, bool dense) {
  if (stopped()) {
    interrupted_ = true;
    return;
  }
  ceres::Solver::Options o;
  o.linear_solver_type = dense ? ceres::DENSE_QR : ceres::SPARSE_NORMAL_CHOLESKY;
  o.max_num_iterations = options_.max_iterations;
  o.num_threads = threads_;
  o.function_tolerance = 1e-12;
  o.gradient_tolerance = 1e-14;
  o.parameter_tolerance = 1e-12;
  o.logging_type = ceres::SILENT;
  Monitor monitor(run_, stage, start_, interrupted_);
  o.callbacks.push_back(&monitor);
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  last_converged_ = summary.termination_type == ceres::CONVERGENCE;
  stages_.push_back({stage, static_cast<int>(summary.iterations.size()) - 1, summary.initial_cost,
                     summary.final_cost,
                     interrupted_ ? std::string("interrupted") : summary.message,
                     summary.total_time_in_seconds});
}

std::vector<Velocity> Identifier::simulate(const Phi& phi, const PreparedLog& p,
                                           const std::array<double, 2>& x0) const {
  const IdentificationLog& log = *p.log;
  std::vector<Velocity> out(log.size());
  Velocity x(x0[0], x0[1]);
  if (delay_model_) {
    std::size_t j = delayed_command_row(log.t, 0, delay_);
    for (std::size_t k = 0; k < log.size(); ++k) {
      out[k] = x;
      if (k + 1 < log.size()) x = delayed_interval<double>(p, k, phi, x, delay_, j);
    }
    return out;
  }
  for (std::size_t k = 0; k < log.size(); ++k) {
    out[k] = x;
    if (k + 1 < log.size())
      x = rk4_interval<double, double>(phi, x, log.u_ref[k], log.w_ref[k], p.dt[k], p.substeps[k]);
  }
  return out;
}

void Identifier::add_delay_block(ceres::Problem& problem, bool constant) {
  problem.AddParameterBlock(&delay_, 1);
  problem.SetParameterLowerBound(&delay_, 0, 0.0);
  problem.SetParameterUpperBound(&delay_, 0, options_.max_delay_s);
  if (!delay_free_ || constant) problem.SetParameterBlockConstant(&delay_);
}

void Identifier::add_phi_blocks(ceres::Problem& problem) {
  for (int i = 0; i < 6; ++i) {
    problem.AddParameterBlock(&phi_[i], 1);
    if (i < 2) problem.SetParameterLowerBound(&phi_[i], 0, 1e-4);
    if (options_.fixed[i] || held_[i]) problem.SetParameterBlockConstant(&phi_[i]);
  }
}

std::vector<double*> Identifier::phi_ptrs() {
  std::vector<double*> v;
  for (double& p : phi_) v.push_back(&p);
  return v;
}

}  // namespace formtune::identification::detail
