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

#include "formtune/tuning/identification/log.hpp"

namespace formtune {

/// Columns of a generic numeric CSV table, read with the rules of docs/formats.md §4.
struct CsvColumns {
  std::vector<std::string> names;            ///< the requested columns, in request order
  std::vector<std::vector<double>> columns;  ///< one vector per requested name
  std::vector<std::size_t> lines;            ///< 1-based file line of each row
};

/// Reads the named columns of a CSV file. The first column of `required` must be
/// the time column: it is checked to be strictly increasing. Throws InputError
/// naming the file, line and column for: a missing file, a missing or duplicated
/// column, a short row, a non-numeric or non-finite cell, a non-increasing time,
/// or fewer than `min_rows` rows.
CsvColumns read_csv_columns(const std::string& path, const std::vector<std::string>& required,
                            std::size_t min_rows);
/// The same on the text of `path` already read (through io::read_input_file:
/// bounded, a regular file only), for a reader that looks at the text first.
CsvColumns parse_csv_columns(const std::string& path, std::string text,
                             const std::vector<std::string>& required, std::size_t min_rows);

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
