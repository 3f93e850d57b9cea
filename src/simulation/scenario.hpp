// A scenario: robots, reference, initial poses, simulation options,
// disturbance and controller (docs/formats.md §1 without the file format).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "formtune/controllers/cascade.hpp"
#include "formtune/models/reference.hpp"
#include "formtune/models/robot.hpp"

namespace formtune {

struct RobotConfig {
  double a_m = 0.2;                   ///< point-of-interest distance, > 0
  Phi phi = phi_sets::paper();        ///< the plant
  Phi phi_model = phi_sets::paper();  ///< the compensator's model of it
  std::optional<Saturation> saturation;
  /// Command dead time [s] (>= 0, sampled mode only): a command computed at
  /// t_k reaches the plant at t_k + delay_s; before the first one arrives the
  /// plant receives zero commands.
  double delay_s = 0.0;
  /// The dead time of robot.phi's identified-robot file when it was not
  /// applied: the continuous mode has no dead time (docs/formats.md §1), so
  /// the program warns that it is ignored. 0 when applied or absent.
  double unapplied_file_delay_s = 0.0;
};

/// Sampled mode: at most this many samples (duration / sample_time) per run,
/// refused up front (docs/model.md §5.4): at ~10 µs a sample, more would run
/// for hours.
inline constexpr double kMaxSamples = 1e7;
/// The shortest simulation.duration [s] (docs/formats.md §1): the
/// integrator cannot step over less.
inline constexpr double kMinDuration = 1e-6;

struct SimulationSettings {
  double duration_s = 50.0;
  /// Absent: continuous mode (one ODE). Present: sampled-data mode with a
  /// zero-order hold at this period (docs/model.md §5).
  std::optional<double> sample_time_s;
  double rtol = 1e-8;
  double atol = 1e-10;
  /// Divergence bounds (docs/model.md §5.4): a run in which a robot's speed
  /// |u_i| [m/s] or |w_i| [rad/s] exceeds max_speed, or a command |u_ref,i|,
  /// |w_ref,i| exceeds max_command, ends with status diverged.
  double max_speed = 100.0;
  double max_command = 1000.0;
};

/// Experiment 2's disturbance: from time_s on the plant's parameters are
/// factor ⊙ phi; phi_model is unchanged.
struct Disturbance {
  double time_s = 50.0;
  Phi factor = Phi::Constant(15.0);
};

struct ControllerSpec {
  CascadeKind kind;
  Gains gains;
  /// controller.anti_windup: conditional (true) or none (false, the default):
  /// conditional integration of z_F, z_V while the command saturates
  /// (docs/model.md §1.4); needs robot.saturation.
  bool anti_windup = false;
};

struct Scenario {
  RobotConfig robot;
  ReferenceSpec reference;
  /// The robots' initial states [x y psi u w]: 3 for the triangle, one per
  /// point of reference.shape for the virtual structure.
  std::vector<RobotState> initial = std::vector<RobotState>(3, RobotState::Zero());
  SimulationSettings simulation;
  std::optional<Disturbance> disturbance;
  ControllerSpec controller;

  /// Empty if the scenario is consistent; else "key.path: what was expected"
  /// (the rules of docs/formats.md §1 that do not depend on the file format).
  std::string validate() const;
  /// Values that are valid but most likely meant in other units, one
  /// sentence each ("reference: …"): a reference faster than
  /// robot.saturation.u_max (a rate in deg/s?), robot.a above 1 m (cm?), an
  /// initial psi beyond 2 pi (degrees?). The program prints each as a
  /// warning before the run; nothing here refuses.
  std::vector<std::string> plausibility_warnings() const;
};

/// The controller configuration a scenario implies.
CascadeConfig cascade_config(const Scenario& scenario);

}  // namespace formtune
