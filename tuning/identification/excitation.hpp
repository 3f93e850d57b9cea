// Synthetic identification logs (docs/formats.md §4) from the model of docs/model.md §1: an
// excitation signal sent to a robot with parameters phi, its velocities measured
// at the log times with Gaussian noise. How the tests get data, and how a user
// designs an experiment before running the real robot (`formtune excite`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "formtune/tuning/identification/log.hpp"
#include "formtune/tuning/identification/pose_log.hpp"
#include "formtune/models/robot.hpp"

namespace formtune::identification {

enum class Signal {
  kSteps,   ///< a fixed staircase of (u_ref, w_ref) pairs, one per hold_s
  kPrbs,    ///< amplitude-modulated PRBS: every hold_s/2 each channel, with
            ///< probability 1/2, jumps to a new uniformly drawn level
  kChirp,   ///< sine sweeps, u_ref from f0 to f1 and w_ref from f1 to f0
  kReplay,  ///< a command file's (t, u_ref, w_ref), at its own (irregular) times
};

const char* signal_name(Signal s);

struct ExcitationSettings {
  Signal signal = Signal::kPrbs;
  double duration_s = 120.0;  ///< > 0; for replay, a limit (0 = the whole file)
  double rate_hz = 50.0;      ///< log rate (> 0); replay logs at the file's times
  double u_max = 0.5;         ///< u_ref spans [-0.2 u_max, u_max] [m/s] (> 0)
  double w_max = 1.0;         ///< w_ref spans [-w_max, w_max] [rad/s] (> 0)
  double hold_s = 1.0;        ///< steps: time per level; prbs: twice the clock [s]
  double chirp_f0_hz = 0.02;  ///< chirp: start frequency (> 0)
  double chirp_f1_hz = 1.0;   ///< chirp: end frequency (> 0)
  double noise_u = 0.0;       ///< standard deviation of the u measurement noise [m/s]
  double noise_w = 0.0;       ///< standard deviation of the w measurement noise [rad/s]
  std::uint64_t seed = 1;     ///< same seed, same log (commands and noise)
  /// Measurement noise colour: each channel's noise is the AR(1) sequence
  /// n_k = rho n_k-1 + sqrt(1 - rho^2) sigma e_k (std sigma at every sample), in
  /// [0, 1); 0 = white.
  double noise_ar1 = 0.0;
  /// Command dead time [s] (>= 0): the robot acts at t on the command of time t - delay_s.
  double delay_s = 0.0;
  /// Pose log (PoseLog): Gaussian noise of the measured x, y [m] and psi [rad].
  double pose_noise_xy = 0.0;
  double pose_noise_psi = 0.0;
  Velocity initial = Velocity::Zero();  ///< (u, w) at the first sample
  double max_step_s = 1e-3;             ///< RK4 substep of the "true" robot (> 0)

  /// Empty if the settings are consistent; else "excitation option NAME =
  /// VALUE: the rule it broke" (make_commands and excite throw InputError with it).
  std::string validate() const;
};

/// The commands of a steps, prbs or chirp experiment at t_k = k / rate_hz,
/// k = 0 .. round(duration rate). Deterministic in the options (and the seed).
CommandLog make_commands(const ExcitationSettings& options);

/// The log of a robot with parameters phi (phi1, phi2 > 0) driven by `commands`
/// (held from each time to the next): measured u, w at each command time,
/// integrated with RK4 substeps of at most max_step_s, plus noise from the seed.
/// For replay the commands are first limited to duration_s (when > 0) and their
/// times shifted to start at 0. With `poses`, also the pose log at the same
/// times, integrated from (0, 0, 0) with the velocities (xdot = u cos psi,
/// ydot = u sin psi, psidot = w), with its own noise stream: asking for poses
/// does not change the velocity log.
IdentificationLog excite(const Phi& phi, CommandLog commands, const ExcitationSettings& options,
                         PoseLog* poses = nullptr);

}  // namespace formtune::identification
