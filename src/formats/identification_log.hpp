// Identification logs (docs/formats.md §4): one CSV file per robot run, a header row, then
// one row per sample; `#` comment lines and blank lines are allowed anywhere.
//
// Required columns (any order, named exactly): t, u_ref, w_ref, u, w. The commands
// of a row are held from that row's t to the next row's (zero-order hold); u, w
// are the velocities measured at t. Other columns are ignored.
//
// The structs (IdentificationLog, CommandLog, kMinLogSamples) are the numeric
// layer's, formtune/tuning/identification/log.hpp.
#pragma once

#include <cstddef>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "formtune/formats/csv_table.hpp"
#include "formtune/tuning/identification/log.hpp"

namespace formtune {

/// Reads an identification log (docs/formats.md §4). Throws InputError as read_csv_columns.
IdentificationLog read_identification_log(const std::string& path);
/// The same on the text of `path` already read (parse_csv_columns).
IdentificationLog parse_identification_log(const std::string& path, std::string text);

/// Reads a command file (columns t, u_ref, w_ref; other columns ignored; at least
/// two rows). Throws InputError as read_csv_columns.
CommandLog read_command_log(const std::string& path);

/// Writes a log in the docs/formats.md §4 format: the comment lines (each prefixed "# "),
/// the header `t,u_ref,w_ref,u,w`, then one row per sample with 17 significant
/// digits at most (round-trip exact; same input, same bytes).
void write_identification_log(std::ostream& out, const IdentificationLog& log,
                              const std::vector<std::string>& comments = {});

}  // namespace formtune
