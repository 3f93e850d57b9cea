#include "formtune/models/number_text.hpp"
#include "formtune/simulation/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace formtune {

namespace {
bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }

std::string phi_problem(const Phi& phi) {
  if (!phi.allFinite()) return "expected 6 finite numbers";
  if (!(phi(0) > 0.0) || !(phi(1) > 0.0)) return "expected phi1 > 0 and phi2 > 0";
  return {};
}
}  // namespace

std::string Scenario::validate() const {
  if (!finite_positive(robot.a_m)) return "robot.a: expected a number > 0";
  if (auto p = phi_problem(robot.phi); !p.empty()) return "robot.phi: " + p;
  if (auto p = phi_problem(robot.phi_model); !p.empty()) return "robot.phi_model: " + p;
  if (robot.saturation) {
    if (!finite_positive(robot.saturation->u_max))
      return "robot.saturation.u_max: expected a number > 0";
    if (!finite_positive(robot.saturation->w_max))
      return "robot.saturation.w_max: expected a number > 0";
  }
  const ReferenceSpec& r = reference;
  if (r.type == PathType::kLine) {
    if (!std::isfinite(r.line_x0_m) || !std::isfinite(r.line_y0_m))
      return "reference.start: expected 2 finite numbers";
    // The direction is stored as a unit vector (the reader normalises it).
    if (!std::isfinite(r.line_ux) || !std::isfinite(r.line_uy) ||
        std::abs(std::hypot(r.line_ux, r.line_uy) - 1.0) > 1e-12)
      return "reference.direction: expected a finite non-zero vector";
    if (!finite_positive(r.line_speed_m_per_s)) return "reference.speed: expected a number > 0";
  } else if (r.type == PathType::kWaypoints) {
    if (!r.waypoints) return "reference: a waypoint path without its waypoints";
    if (r.waypoints->has_theta() && r.theta_tangent)
      return "reference.theta: the waypoints' theta column sets the heading; expected no "
             "'theta: tangent'";
    if (!r.waypoints->has_theta() && r.theta_tangent && !r.waypoints->moves())
      return "reference.theta: the waypoint path never moves (speed < 1e-9 m/s at every "
             "waypoint), so it has no tangent heading; expected a number";
  } else {
    if (!std::isfinite(r.center_x_m) || !std::isfinite(r.center_y_m))
      return "reference.center: expected 2 finite numbers";
    if (!finite_positive(r.radius_m)) return "reference.radius: expected a number > 0";
    if (!std::isfinite(r.rate_rad_per_s)) return "reference.rate: expected a finite number";
    if (r.theta_tangent && r.rate_rad_per_s == 0.0)
      return "reference.rate: expected a nonzero number with theta: tangent";
  }
  if (r.shape) {
    // The virtual structure (docs/model.md §2.7): N robots, one per point.
    if (std::string p = r.shape->problem(); !p.empty()) return p;
    if (static_cast<int>(initial.size()) != r.shape->robots())
      return "initial: expected " + std::to_string(r.shape->robots()) +
             " robots (one per point of reference.shape), got " + std::to_string(initial.size());
  } else {
    if (!finite_positive(r.d1_m)) return "reference.d1: expected a number > 0";
    if (!finite_positive(r.d2_m)) return "reference.d2: expected a number > 0";
    if (!(std::isfinite(r.beta_rad) && r.beta_rad > 0.0 && r.beta_rad < M_PI))
      return "reference.beta: expected a number in (0, pi)";
    if (initial.size() != 3)
      return "initial: expected a list of exactly 3 robots for the triangle's d1, d2, beta, got " +
             std::to_string(initial.size()) +
             " (reference.shape gives a formation of any N robots)";
  }
  if (!r.theta_tangent && !std::isfinite(r.theta_const_rad))
    return "reference.theta: expected 'tangent' or a finite number";
  for (std::size_t i = 0; i < initial.size(); ++i)
    if (!initial[i].allFinite())
      return "initial[" + std::to_string(i) + "]: expected finite x, y, psi, u, w";
  const SimulationSettings& s = simulation;
  if (!finite_positive(s.duration_s)) return "simulation.duration: expected a number > 0";
  if (s.duration_s < kMinDuration)
    return "simulation.duration: expected at least " + number_text(kMinDuration) +
           " s (a shorter run cannot be integrated), got " + number_text(s.duration_s);
  if (r.type == PathType::kWaypoints && r.waypoints &&
      !(r.waypoints->t_begin_s() <= 0.0 && s.duration_s <= r.waypoints->t_end_s()))
    return "simulation.duration: the run [0, " + number_text(s.duration_s) +
           "] s must lie within the waypoints' time span [" +
           number_text(r.waypoints->t_begin_s()) + ", " + number_text(r.waypoints->t_end_s()) +
           "] s" + (r.waypoints_file.empty() ? "" : " (" + r.waypoints_file + ")");
  if (!finite_positive(s.rtol)) return "simulation.rtol: expected a number > 0";
  if (!finite_positive(s.atol)) return "simulation.atol: expected a number > 0";
  if (!finite_positive(s.max_speed))
    return "simulation.divergence.max_speed: expected a number > 0";
  if (!finite_positive(s.max_command))
    return "simulation.divergence.max_command: expected a number > 0";
  if (s.sample_time_s) {
    const double Ts = *s.sample_time_s;
    if (!finite_positive(Ts)) return "simulation.sample_time: expected a number > 0";
    const double n = std::round(s.duration_s / Ts);
    if (!(n <= kMaxSamples)) {
      std::ostringstream os;
      os.precision(6);
      os << "simulation.sample_time: " << s.duration_s / Ts << " samples in " << s.duration_s
         << " s, more than the limit of " << kMaxSamples
         << " per run (a run that long would take hours)";
      return os.str();
    }
    if (n < 1.0 || std::abs(n * Ts - s.duration_s) > 1e-9 * s.duration_s) {
      return "simulation.duration: expected a whole number of sample_time (" + number_text(Ts) +
             "), got " + number_text(s.duration_s / Ts) + " samples";
    }
  }
  if (disturbance) {
    if (!(std::isfinite(disturbance->time_s) && disturbance->time_s >= 0.0))
      return "disturbance.time: expected a number >= 0";
    if (!(disturbance->time_s < s.duration_s)) {
      return "disturbance.time: expected a time before the end of the run (simulation.duration = " +
             number_text(s.duration_s) + " s), got " + number_text(disturbance->time_s);
    }
    if (!disturbance->factor.allFinite()) return "disturbance.factor: expected finite numbers";
    if (!(disturbance->factor(0) > 0.0) || !(disturbance->factor(1) > 0.0))
      return "disturbance.factor: expected the factors of phi1 and phi2 > 0";
  }
  if (!(std::isfinite(robot.delay_s) && robot.delay_s >= 0.0))
    return "robot.delay: expected a number >= 0";
  if (robot.delay_s > 0.0 && !s.sample_time_s)
    return "robot.delay: a command dead time needs sampled mode; expected 0, or set "
           "simulation.sample_time";
  if (auto g = formation_gain_size_problem(controller.gains, 2 * static_cast<int>(initial.size()));
      !g.empty())
    return "controller.gains." + g;
  if (auto g = validate_gains(controller.gains); !g.empty()) return "controller.gains." + g;
  if (controller.anti_windup && !robot.saturation)
    return "controller.anti_windup: expected robot.saturation too (without it no command "
           "saturates, "
           "so there is nothing to hold)";
  if (controller.kind.inner == InnerLaw::kSmcv &&
      controller.gains.switch_function == SwitchFunction::kSign && !s.sample_time_s)
    return "controller.gains.switch: 'sign' makes the continuous closed loop not an ODE; "
           "expected sigmoid, tanh or sat, or set simulation.sample_time";
  return {};
}

CascadeConfig cascade_config(const Scenario& scenario) {
  CascadeConfig c;
  c.kind = scenario.controller.kind;
  c.formation =
      scenario.reference.shape ? FormationModel::kVirtualStructure : FormationModel::kTriangle;
  c.robots = static_cast<int>(scenario.initial.size());
  c.gains = scenario.controller.gains;
  c.a_m = scenario.robot.a_m;
  c.phi_model = scenario.robot.phi_model;
  c.saturate = scenario.robot.saturation.has_value();
  if (c.saturate) c.saturation = *scenario.robot.saturation;
  c.anti_windup = scenario.controller.anti_windup;
  return c;
}

namespace {

/// The largest centroid speed of the reference over the run [m/s]: closed
/// forms for the analytic paths (the lemniscate's is sqrt(2) R |w| at its
/// crossing), the largest at the waypoints and midway between them for a
/// waypoint path (bounded by its rows).
double largest_reference_speed(const ReferenceSpec& r, double duration_s) {
  switch (r.type) {
    case PathType::kCircle: return r.radius_m * std::abs(r.rate_rad_per_s);
    case PathType::kLemniscate: return std::sqrt(2.0) * r.radius_m * std::abs(r.rate_rad_per_s);
    case PathType::kLine: return r.line_speed_m_per_s;
    case PathType::kWaypoints: {
      double largest = 0.0;
      const std::vector<double>& t = r.waypoints->times();
      for (std::size_t i = 0; i < t.size() && t[i] <= duration_s; ++i)
        for (const double at : {t[i], i + 1 < t.size() ? 0.5 * (t[i] + t[i + 1]) : t[i]}) {
          const PathDerivatives p = r.waypoints->derivatives(at);
          largest = std::max(largest, std::hypot(p.x[1], p.y[1]));
        }
      return largest;
    }
  }
  return 0.0;
}

}  // namespace

std::vector<std::string> Scenario::plausibility_warnings() const {
  std::vector<std::string> out;
  if (robot.saturation) {
    const double speed = largest_reference_speed(reference, simulation.duration_s);
    if (speed > robot.saturation->u_max)
      out.push_back(
          "reference: the centroid's path asks for " + number_text(speed) +
          " m/s, more than robot.saturation.u_max = " + number_text(robot.saturation->u_max) +
          " m/s (a rate given in deg/s instead of rad/s?)");
  }
  if (robot.a_m > 1.0)
    out.push_back("robot.a: " + number_text(robot.a_m) +
                  " m from the axle to the point of interest (a length in cm instead of m?)");
  for (std::size_t i = 0; i < initial.size(); ++i)
    if (std::abs(initial[i](2)) > 2.0 * M_PI)
      out.push_back("initial[" + std::to_string(i) + "].psi: " + number_text(initial[i](2)) +
                    " rad, more than 2 pi (an angle in degrees instead of radians?)");
  return out;
}

}  // namespace formtune
