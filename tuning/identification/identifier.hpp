// The state the identification stages share (internal to formtune::identification):
// the parameters, the prepared logs, the noise estimates, the solver and its
// progress. The stages are defined by responsibility:
//   identifier.cpp      set-up, the Ceres solve, simulation, start sanitizing
//   equation_error.cpp  the equation-error regressor and its problem
//   output_error.cpp    multiple and single shooting (the output-error problems)
// and identify.cpp runs them (identification.hpp).
#pragma once

#include <ceres/ceres.h>

#include <array>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "formtune/tuning/identification/identification.hpp"
#include "formtune/tuning/identification/residuals.hpp"

namespace formtune::identification::detail {

using Clock = std::chrono::steady_clock;

// Problems own their cost functions.
inline ceres::Problem::Options problem_options() {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  return o;
}

class Identifier {
 public:
  Identifier(const std::vector<IdentificationLog>& logs, const IdentificationSettings& options,
             const IdentifyOptions& run);

  Phi phi() const { return Eigen::Map<const Phi>(phi_); }
  bool interrupted() const { return interrupted_; }
  bool stopped() const { return interrupted_ || (run_.stop && run_.stop->load()); }
  std::vector<SolverStage>& stages() { return stages_; }
  double noise_u() const { return noise_u_; }
  double noise_w() const { return noise_w_; }

  // ---- equation error (equation_error.cpp) ----------------------------------
  // Builds the regressor rows and fits them: pass 1 unweighted least squares,
  // pass 2 weighted (and with the robust loss) by the pass-1 residual scales.
  void equation_error();
  // The equation-error problem on the rows at the given weights and loss.
  std::unique_ptr<ceres::Problem> equation_error_problem(const Weights& wt, Loss loss);
  // ... at the final weights and the chosen loss (for the covariance).
  std::unique_ptr<ceres::Problem> equation_error_problem() {
    return equation_error_problem(ee_weights_, options_.loss);
  }
  std::size_t equation_error_rows() const { return ee_rows_; }

  // ---- start and plausibility (identifier.cpp) ------------------------------
  // Whether the last solve converged to a stable robot with time constants in
  // [1 ms, 100 s], coupling terms below 10 and phi1, phi2 off their bounds.
  bool plausible() const;
  // A start the output-error fit can integrate: a channel whose equation-error
  // estimate is not a stable first-order lag with a time constant in
  // [1 ms, 100 s] starts from the initial guess instead.
  void sanitize_start();

  // ---- output error (output_error.cpp) --------------------------------------
  // RK4 substeps from the intervals, and a tenth of the fastest time constant of
  // the current estimate (so a stiff robot is integrated as accurately).
  void size_substeps();
  // The multiple-shooting problem; segment states start from the smoothed
  // measurements the first time and keep their values across rebuilds.
  std::unique_ptr<ceres::Problem> multiple_shooting_problem();
  // After multiple shooting: each log's first segment state starts single
  // shooting, and the noise is re-estimated from the model's residuals.
  void finish_multiple_shooting();
  void reestimate_noise();
  // Single shooting over every log (one initial state per log): the exact
  // output-error cost. With phi_constant, only the initial states are free.
  std::unique_ptr<ceres::Problem> single_shooting_problem(std::vector<std::array<double, 2>>& x0,
                                                          const std::vector<PreparedLog>& logs,
                                                          bool phi_constant);
  std::unique_ptr<ceres::Problem> output_error_problem();

  // ---- dead time (output_error.cpp) -----------------------------------------
  // Whether the model has a command dead time, and whether it is estimated.
  bool delay_model() const { return delay_model_; }
  bool delay_free() const { return delay_free_; }
  double& delay() { return delay_; }
  // The start of the estimated dead time: the grid point over [0, max_delay_s]
  // (steps of the shortest median sample interval) whose simulation at the
  // current phi fits best, refined with the equation error at that delay, twice.
  void profile_delay();

  // ---- shared (identifier.cpp) -----------------------------------------------
  void solve(ceres::Problem& problem, const std::string& stage, bool dense);
  std::vector<Velocity> simulate(const Phi& phi, const PreparedLog& p,
                                 const std::array<double, 2>& x0) const;
  void add_phi_blocks(ceres::Problem& problem);
  // The dead-time block (when the model has one): bounded to [0, max_delay_s],
  // constant unless estimated (or `constant`).
  void add_delay_block(ceres::Problem& problem, bool constant = false);
  std::vector<double*> phi_ptrs();

  double* phi_data() { return phi_; }
  std::array<bool, 6>& held() { return held_; }
  std::vector<PreparedLog>& prepared() { return prepared_; }
  std::vector<std::array<double, 2>>& initial_states() { return initial_states_; }
  double loss_scale() const { return scale_; }
  const IdentificationSettings& options() const { return options_; }

 private:
  const IdentificationSettings& options_;
  const IdentifyOptions& run_;
  Clock::time_point start_;
  int threads_ = 1;
  double scale_ = 0.0;
  double phi_[6] = {};
  std::array<bool, 6> held_{};
  std::vector<PreparedLog> prepared_;
  std::vector<std::array<double, 2>> segment_states_, initial_states_;
  std::vector<std::size_t> first_segment_;
  RegressorRows rows_;
  std::size_t ee_rows_ = 0;
  Weights ee_weights_;
  double noise_u_ = 1.0, noise_w_ = 1.0;
  double delay_ = 0.0;
  bool delay_model_ = false, delay_free_ = false;
  bool interrupted_ = false;
  bool last_converged_ = false;
  std::vector<SolverStage> stages_;
};

}  // namespace formtune::identification::detail
