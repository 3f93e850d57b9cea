// The closed loop integrated by SUNDIALS CVODES (docs/model.md §5) and its metrics
// (docs/model.md §6).
//
// Continuous mode: one ODE of 27 states — 15 robot states (x, y, psi, u, w per
// robot), z_F (6), z_V (6) — with the 19 metric integrals as CVODES
// quadratures (under error control, outside the Newton system).
// Sampled mode: the controller runs at t_k = k Ts with a zero-order hold and
// an explicit Dormand–Prince 5(4) integrates the 15 plant states and the 19
// metric integrals (as states, under the same error control) between
// samples, restarting at every t_k (simulation/detail/dormand_prince.hpp).
// The disturbance time is always a restart point (no step across it).
#pragma once

#include <array>
#include <atomic>
#include <string>
#include <vector>

#include "formtune/simulation/scenario.hpp"

namespace formtune {

/// Integrals over [0, duration] of the formation error q~ (theta wrapped),
/// per formation variable in the order of q: [d1 d2 beta xc yc theta] for
/// the triangle, [rho1 bx2 by2 … xc yc theta] (2N) for the virtual structure
/// (docs/model.md §6, formation_variable_names).
struct Metrics {
  Metrics() : Metrics(6) {}
  explicit Metrics(int size)
      : ise(Eigen::VectorXd::Zero(size)),
        iae(Eigen::VectorXd::Zero(size)),
        itae(Eigen::VectorXd::Zero(size)) {}
  Eigen::VectorXd ise;   ///< ∫ q~_j² dt
  Eigen::VectorXd iae;   ///< ∫ |q~_j| dt
  Eigen::VectorXd itae;  ///< ∫ t |q~_j| dt
  double effort = 0.0;   ///< ∫ |U_ref|² dt, every robot's commands as sent
};

/// One row of the time series written by --trace (vectors over q, or over
/// the robots' commands [u_ref1 w_ref1 …]).
struct TraceSample {
  double t_s = 0.0;
  Eigen::VectorXd q;
  Eigen::VectorXd q_d;
  std::vector<RobotState> robots;
  Eigen::VectorXd U_c;
  Eigen::VectorXd U_ref;
  /// The integral states there (not written to the CSV): continuous mode
  /// z_F(t), z_V(t); sampled mode z_F,k and z_V,k.
  Eigen::VectorXd z_F;
  Eigen::VectorXd z_V;
};

enum class SimulationStatus {
  kOk,
  kDegenerateFormation,  ///< docs/model.md §2: collinear, coincident, r1 at centroid, singular J
  kIntegratorFailure,    ///< CVODES gave up (error test, convergence, too many steps)
  kNonFinite,            ///< a non-finite value appeared in the state or the metrics
  kInterrupted,          ///< the caller's stop flag was raised
  kDiverged,             ///< a speed or command beyond simulation.divergence (docs/model.md §5.4)
};
const char* status_name(SimulationStatus status);

/// What a run returns (like ceres::Solver::Summary): metrics, final state,
/// solver statistics, and on failure when and why.
struct SimulationResult {
  SimulationStatus status = SimulationStatus::kOk;
  std::string message;  ///< empty when ok; else "t = …: reason"
  double failure_time_s = 0.0;

  std::string controller;  ///< cascade name
  /// The names of q's variables in order (formation_variable_names): what
  /// the per-variable metrics, final_q and the trace's q are of.
  std::vector<std::string> variables = {"d1", "d2", "beta", "xc", "yc", "theta"};
  bool sampled = false;  ///< mode
  Metrics metrics;
  double final_time_s = 0.0;
  Eigen::VectorXd final_q = Eigen::VectorXd::Zero(6);
  std::vector<RobotState> final_robots = std::vector<RobotState>(3, RobotState::Zero());
  long steps = 0;  ///< integrator steps (CVODES or Dormand–Prince), summed over restarts
  long rhs_evaluations = 0;        ///< right-hand side calls, incl. difference-quotient Jacobians
  long restarts = 0;               ///< integrator (re)starts
  std::vector<TraceSample> trace;  ///< filled when SimulateOptions::record_trace

  bool ok() const { return status == SimulationStatus::kOk; }
};

struct SimulateOptions {
  /// Records the trace without changing the integration: continuous mode
  /// interpolates CVODES's dense output at the trace times, so the metrics,
  /// the steps and a failure time are the same with and without a trace.
  bool record_trace = false;
  /// Trace spacing in continuous mode [s]; sampled mode records every t_k.
  double trace_interval_s = 0.1;
  /// Checked at every right-hand-side evaluation; when it becomes true the
  /// run stops at once with kInterrupted.
  const std::atomic<bool>* stop = nullptr;
  /// A deterministic work limit: more than this many integrator steps in all
  /// (summed over restarts) ends the run as an integrator failure ("too much
  /// work"), so that an optimizer can drop a chattering loop early. 0: only
  /// the built-in bound of 200000 steps per integrator call.
  long max_steps = 0;
};

/// The names of q's variables in order: the triangle's d1, d2, beta, xc,
/// yc, theta, or the virtual structure's rho1, bx2, by2, …, xc, yc, theta
/// (docs/model.md §2.7), as every table, --json, trace and Python shows them.
std::vector<std::string> formation_variable_names(const Scenario& scenario);

/// At most this many trace rows per run (SimulateOptions::record_trace):
/// duration / trace_interval_s + 2 in continuous mode, the samples + 1 in
/// sampled mode. About 320 bytes each in memory.
inline constexpr double kMaxTraceRows = 1e6;

/// Empty if the trace the options ask for is within kMaxTraceRows (and the
/// interval is a finite number > 0); else why not.
std::string trace_size_problem(const Scenario& scenario, const SimulateOptions& options);

/// Simulates one scenario. Throws InputError if the scenario is invalid
/// (Scenario::validate) or the trace too large (trace_size_problem);
/// numerical failures are returned in the result.
SimulationResult simulate(const Scenario& scenario, const SimulateOptions& options = {});

}  // namespace formtune
