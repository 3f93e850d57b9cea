// The exact derivatives of a run's ISE and effort (docs/model.md §6) with
// respect to controller gains: what the gradient of the tuning cost is built
// from (formtune/tuning/gains/cost.hpp, docs/tuning.md "The gradient").
//
// Continuous mode: CVODES forward sensitivities of the 27-state closed loop
// (staggered corrector, error control on the sensitivities with CVODES's
// estimated tolerances), and quadrature sensitivities of the ISE and effort
// integrals, also under error control. The sensitivity right-hand side is
// forward-mode AD of the same templated cascade and plant code the
// simulator runs (a ceres::Jet over the gains, nested over the one-direction
// Jet that gives Udot_c, docs/model.md §5.1), not difference quotients. At
// the disturbance the integrator restarts with the state and the
// sensitivities it reached (the disturbance time does not depend on the
// gains, so the sensitivities are continuous there).
//
// Sampled mode: forward-mode AD through the sampled simulation itself: the
// discrete controller (docs/model.md §5.2) and the Dormand–Prince steps
// between samples run on Jets, with every step size and accept decision
// taken from the values (so they are constants of the run). The result is
// the exact derivative of the discrete map that computes the cost, without
// a second set of sensitivity equations to keep consistent with it (the
// integrator is explicit and restarts at every sample, so discrete
// sensitivities would be this same computation written out by hand).
//
// Saturation and anti-windup are decided on the values: a clamped command
// is the constant limit (derivative 0), a held integrator has rate 0. Both
// are exact wherever no command sits exactly at a limit.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "formtune/simulation/simulator.hpp"

namespace formtune {

/// One parameter of a gradient: a numeric gain of docs/model.md §4.6, one of
/// its components, or (component -1) every component moved together, as a
/// tuned value shared by the components (then the derivative is the sum of
/// the partial derivatives over the components).
struct GainParameter {
  std::string gain;    ///< e.g. "kV"
  int component = -1;  ///< 0-based, or -1: all components
};

/// What simulate_sensitivities returns.
struct MetricSensitivities {
  /// The run that computed them: its status, message, steps and, in
  /// continuous mode, metrics.ise and metrics.effort of that run (its steps
  /// follow the sensitivities' error control too, so they differ from
  /// simulate()'s at the tolerance; IAE and ITAE are not integrated).
  SimulationResult run;
  Eigen::Matrix<double, 6, Eigen::Dynamic> ise;  ///< d ISE_j / d p_i, 6 × P
  Eigen::VectorXd effort;                        ///< d effort / d p_i, P
};

/// Empty if the metrics of this scenario are differentiable in the gains;
/// else why not ("controller.gains.switch: …"): the `sign` and `sat`
/// switching functions of an *-smcv cascade (a jump, and kinks at
/// |s| = switch_width), continuous-mode anti-windup (the integrators' rates
/// switch on and off with the state: the cost has kinks there), and a
/// command delay (robot.delay, not followed by the sampled-mode derivative).
std::string sensitivity_problem(const Scenario& scenario);

/// Simulates `scenario` with the derivatives of its ISE and effort with
/// respect to `parameters` (in the gains' natural units). Throws InputError
/// if the scenario is invalid, a parameter names no gain or a component out
/// of range, or sensitivity_problem() is not empty; numerical failures are
/// returned in run (then ise and effort are zero).
MetricSensitivities simulate_sensitivities(const Scenario& scenario,
                                           const std::vector<GainParameter>& parameters,
                                           const SimulateOptions& options = {});

}  // namespace formtune
