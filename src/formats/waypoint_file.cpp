#include "formtune/formats/waypoint_file.hpp"

#include <cmath>
#include <numbers>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/csv_table.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/models/number_text.hpp"

namespace formtune {

namespace {

/// "FILE: line L" for a file's row, "SOURCE: row i" (from 0) for an inline row.
std::string row_place(const WaypointRows& rows, std::size_t i) {
  if (i < rows.lines.size()) return rows.source + ": line " + std::to_string(rows.lines[i]);
  return rows.source + ": row " + std::to_string(i);
}

}  // namespace

WaypointRows read_waypoint_file(const std::string& path, std::size_t max_rows) {
  const CsvTableSpec spec{.required = {"x", "y"},
                          .optional = {"t", "theta"},
                          .time_column = "t",
                          .min_rows = kMinWaypoints,
                          .max_rows = max_rows,
                          .max_rows_reason = "the limit of a waypoint path"};
  CsvColumns table = parse_csv_table(
      path, io::read_input_file(path, io::kMaxWaypointFileBytes, "waypoint file"), spec);
  WaypointRows rows;
  rows.source = path;
  rows.x = std::move(table.columns[0]);
  rows.y = std::move(table.columns[1]);
  rows.t = std::move(table.columns[2]);
  rows.theta = std::move(table.columns[3]);
  rows.lines = std::move(table.lines);
  rows.theta_column = table.positions[3];
  return rows;
}

std::shared_ptr<const WaypointPath> make_waypoint_path(const WaypointRows& rows,
                                                       std::optional<double> speed_m_per_s) {
  const std::size_t n = rows.x.size();
  if (rows.y.size() != n || (!rows.t.empty() && rows.t.size() != n) ||
      (!rows.theta.empty() && rows.theta.size() != n))
    throw InputError(rows.source + ": the columns differ in length (x " + std::to_string(n) +
                     ", y " + std::to_string(rows.y.size()) + ", t " +
                     std::to_string(rows.t.size()) + ", theta " +
                     std::to_string(rows.theta.size()) + ")");
  if (n < kMinWaypoints)
    throw InputError(rows.source + ": a waypoint path needs at least " +
                     std::to_string(kMinWaypoints) + " rows, got " + std::to_string(n));
  if (n > kMaxWaypointRows)
    throw InputError(rows.source + ": more than " + std::to_string(kMaxWaypointRows) +
                     " rows (the limit of a waypoint path)");
  for (std::size_t i = 0; i < n; ++i)
    for (const auto* column : {&rows.t, &rows.x, &rows.y, &rows.theta})
      if (!column->empty() && !std::isfinite((*column)[i]))
        throw InputError(row_place(rows, i) + ": expected finite numbers, got " +
                         number_text((*column)[i]));
  for (std::size_t i = 1; i < rows.t.size(); ++i)
    if (!(rows.t[i] > rows.t[i - 1]))
      throw InputError(row_place(rows, i) + " (t): time must be strictly increasing, got " +
                       number_text(rows.t[i]) + " after " + number_text(rows.t[i - 1]));
  // The unwrapping ambiguity of waypoint_path.hpp, located in the file.
  for (std::size_t i = 1; i < rows.theta.size(); ++i)
    if (std::abs(rows.theta[i] - rows.theta[i - 1]) > std::numbers::pi)
      throw InputError(
          row_place(rows, i) +
          (rows.theta_column > 0 ? ", column " + std::to_string(rows.theta_column) : "") +
          " (theta): theta jumps by " + number_text(rows.theta[i] - rows.theta[i - 1]) +
          " rad from the row before, more than pi: a wrap or a fast turn is "
          "ambiguous (unwrap the column or add rows)");
  std::vector<double> times;
  if (rows.t.empty()) {
    if (!speed_m_per_s)
      throw InputError(rows.source +
                       ": no t column: expected one, or reference.speed to time the path by "
                       "its arc length");
    for (std::size_t i = 1; i < n; ++i)
      if (rows.x[i] == rows.x[i - 1] && rows.y[i] == rows.y[i - 1])
        throw InputError(row_place(rows, i) +
                         ": the same point as the row before; timing by the arc length needs "
                         "distinct consecutive points (give a t column to stop on a point)");
    try {
      times = WaypointPath::arc_length_times(rows.x, rows.y, *speed_m_per_s);
    } catch (const InputError& e) {
      throw InputError(rows.source + ": " + e.what());
    }
  } else if (speed_m_per_s) {
    throw InputError(rows.source +
                     ": has a t column and the scenario gives reference.speed: expected one of "
                     "them (the times, or the speed that makes them)");
  }
  const std::vector<double>& t = rows.t.empty() ? times : rows.t;
  try {
    if (rows.theta.empty()) return std::make_shared<const WaypointPath>(t, rows.x, rows.y);
    return std::make_shared<const WaypointPath>(t, rows.x, rows.y, rows.theta);
  } catch (const InputError& e) {
    throw InputError(rows.source + ": " + e.what());
  }
}

}  // namespace formtune
