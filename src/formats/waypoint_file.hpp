// Waypoint paths (docs/formats.md §1, `reference: {type: waypoints}`): the
// rows a user's file (or a scenario's inline lists) gives, and the path they
// make. The file is a numeric CSV table (csv_table.hpp) with the columns
// x, y and optionally t and theta:
//
//   # a survey leg from a planner
//   t,x,y
//   0,0,0
//   1,0.5,0.02
//   ...
//
// With t, the centroid passes through (x_i, y_i) at t_i; without t, the
// scenario gives `speed` and the times come from the arc length
// (docs/model.md §3.7). Every refusal names the file, line and column.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "formtune/models/waypoint_path.hpp"

namespace formtune {

/// The most rows a waypoint path may have (docs/formats.md §8): a 10^7-row
/// path fits in about 1.4 GB while it is fitted (waypoint_path.hpp).
inline constexpr std::size_t kMaxWaypointRows = 10'000'000;

/// The rows of a waypoint path as given: t and theta empty when not given.
/// `source` is the file (or the key of inline rows) and `lines` each row's
/// 1-based file line (empty for inline rows), for messages.
struct WaypointRows {
  std::string source;
  std::vector<double> t, x, y, theta;
  std::vector<std::size_t> lines;
  std::size_t theta_column = 0;  ///< the theta column's 1-based position in the file (0: none)
};

/// Reads a waypoint CSV file. Throws InputError naming the file, line and
/// column for: a missing or unreadable file, a missing x or y column, a
/// non-numeric or non-finite cell, repeated or decreasing times, fewer than 6
/// rows, more than max_rows rows.
WaypointRows read_waypoint_file(const std::string& path, std::size_t max_rows = kMaxWaypointRows);

/// The path through the rows: with times as given, without them timed by
/// the arc length at `speed_m_per_s` (then required; refused with times).
/// Throws InputError naming `source` and the line (or row) for: a theta jump
/// larger than pi between rows, two equal consecutive points without times,
/// times too close to carry the spline.
std::shared_ptr<const WaypointPath> make_waypoint_path(const WaypointRows& rows,
                                                       std::optional<double> speed_m_per_s);

}  // namespace formtune
