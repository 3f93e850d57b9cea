// Identification logs from poses (`formtune log from-poses`): a pose log
// (t, x, y, psi from odometry or motion capture, irregular, with gaps) and a
// command log (t, u_ref, w_ref) become the identification log of
// docs/formats.md §4, with a `segment` column where gaps cut the poses into
// separate stretches.
//
//   - the poses are cut into segments at every gap longer than max_gap_s;
//   - the heading is unwrapped (steps of more than pi are taken as wraps);
//   - each segment is resampled on a uniform grid at rate_hz (multiples of
//     1/rate_hz), at least half_window_s from its ends and not before the first
//     command, by local polynomial (Savitzky–Golay) fits of x, y and psi of
//     degree `degree` over +-half_window_s: their value and slope there;
//   - u = xdot cos psi + ydot sin psi (the velocity along the heading, the same
//     for every point on the robot's axis), w = psidot;
//   - the lateral velocity v = -xdot sin psi + ydot cos psi - a w, which the
//     non-holonomic model says is 0 for a point at `offset_a` ahead of the axle
//     (docs/model.md §1.1), is kept as a data-quality figure;
//   - the commands are zero-order held: each sample gets the last command at or
//     before its time.
//
// Reading and writing pose logs and segmented logs:
// formtune/formats/pose_log_file.hpp.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "formtune/tuning/identification/log.hpp"

namespace formtune {

/// Poses at times t [s]: x, y [m] and the heading psi [rad] (wrapped or not).
struct PoseLog {
  std::string source;
  std::vector<double> t, x, y, psi;
  std::size_t size() const { return t.size(); }
};

/// At most this many rows in the log log_from_poses makes (README "Limits"):
/// at about 100 bytes a row, the file identify can still read (256 MiB).
inline constexpr double kMaxFromPosesRows = 2e6;
/// The holes FromPosesResult lists (it counts every one).
inline constexpr std::size_t kMaxReportedHoles = 100;

struct FromPosesSettings {
  double rate_hz = 0.0;        ///< output rate; 0 = the poses' median rate
  double half_window_s = 0.0;  ///< smoothing half window; 0 = max(0.1 s, 3 median pose intervals)
  int degree = 4;              ///< local polynomial degree (1..5)
  double max_gap_s =
      0.0;  ///< longest pose interval inside a segment; 0 = max(0.2 s, 10 median intervals)
  double offset_a = 0.0;  ///< the pose point's distance ahead of the wheel axle [m]
};

struct FromPosesResult {
  std::vector<IdentificationLog> segments;                     ///< each a separate experiment
  double rate_hz = 0.0, half_window_s = 0.0, max_gap_s = 0.0;  ///< as used
  std::size_t gaps = 0;              ///< pose intervals longer than max_gap_s
  std::size_t dropped_segments = 0;  ///< too short for a log (< kMinLogSamples samples)
  /// Stretches of the grid left out because their smoothing window reached
  /// into a pose interval longer than the half window (but not longer than
  /// max_gap_s, which cuts the segment): the local fit there would be
  /// one-sided or straddle the hole (docs/identification.md). [first, last]
  /// grid times of the first kMaxReportedHoles; hole_count counts them all.
  std::vector<std::pair<double, double>> holes;
  std::size_t hole_count = 0;
  std::size_t hole_samples = 0;  ///< grid samples left out in all
  double u_rms = 0.0;            ///< rms of u over all samples [m/s]
  double lateral_rms = 0.0;      ///< rms of the lateral velocity [m/s]
  double lateral_max_abs = 0.0;
};

/// Throws InputError for options out of range, a rate that would make more
/// than kMaxFromPosesRows rows, or when no segment overlaps the commands.
FromPosesResult log_from_poses(const PoseLog& poses, const CommandLog& commands,
                               const FromPosesSettings& options = {});

}  // namespace formtune
