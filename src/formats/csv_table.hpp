// Numeric CSV tables (docs/formats.md §4's rules, shared by every CSV that
// formtune reads: identification logs, pose logs, command files, waypoint
// paths): a header row naming the columns, then one row per sample;
// `#` comment lines and blank lines are allowed anywhere; a UTF-8 byte order
// mark is skipped. Columns are found by name (any order, others ignored).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace formtune {

/// Columns of a generic numeric CSV table, read with the rules of docs/formats.md §4.
struct CsvColumns {
  std::vector<std::string> names;  ///< required then optional columns, in request order
  std::vector<std::vector<double>>
      columns;                         ///< one vector per name (empty: an optional one absent)
  std::vector<std::size_t> positions;  ///< per name: its 1-based column (0: absent)
  std::vector<std::size_t> lines;      ///< 1-based file line of each row
};

/// What parse_csv_table reads: the required columns (refused when the header
/// lacks one), the optional ones (read when the header has them), whether
/// the first required column is a time that must increase strictly, and the
/// bounds on the number of data rows.
struct CsvTableSpec {
  std::vector<std::string> required;
  std::vector<std::string> optional;
  std::string time_column;
  std::size_t min_rows = 0;
  std::size_t max_rows = static_cast<std::size_t>(-1);
  std::string max_rows_reason;  ///< said when max_rows is exceeded ("the limit of ...")
};

/// Reads the columns of `spec` from the text of `path` (already read through
/// io::read_input_file), with read_csv_columns' checks and messages; more
/// than spec.max_rows rows are refused at the first row too many.
CsvColumns parse_csv_table(const std::string& path, std::string text, const CsvTableSpec& spec);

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

}  // namespace formtune
