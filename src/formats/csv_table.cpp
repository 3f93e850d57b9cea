#include "formtune/formats/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <string_view>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/models/errors.hpp"

namespace formtune {
namespace {

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return std::string(s.substr(b, e - b));
}

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(trim(std::string_view(line).substr(
        start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

// A line that carries no data: blank, or a comment starting with '#'.
bool is_skipped(const std::string& line) {
  for (char c : line) {
    if (c == '#') return true;
    if (c != ' ' && c != '\t' && c != '\r') return false;
  }
  return true;
}

std::string where(const std::string& path, std::size_t line, std::size_t column,
                  const std::string& name) {
  return path + ": line " + std::to_string(line) + ", column " + std::to_string(column) + " (" +
         name + ")";
}

}  // namespace

CsvColumns read_csv_columns(const std::string& path, const std::vector<std::string>& required,
                            std::size_t min_rows) {
  // Bounded (io::kMaxCsvFileBytes), a directory, device or FIFO refused.
  return parse_csv_columns(path, io::read_input_file(path, io::kMaxCsvFileBytes, "CSV log"),
                           required, min_rows);
}

CsvColumns parse_csv_columns(const std::string& path, std::string text,
                             const std::vector<std::string>& required, std::size_t min_rows) {
  CsvTableSpec spec;
  spec.required = required;
  spec.time_column = required.empty() ? "" : required.front();
  spec.min_rows = min_rows;
  return parse_csv_table(path, std::move(text), spec);
}

CsvColumns parse_csv_table(const std::string& path, std::string text, const CsvTableSpec& spec) {
  const std::vector<std::string>& required = spec.required;
  const std::size_t min_rows = spec.min_rows;
  // A UTF-8 byte order mark (spreadsheet exports) is skipped.
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
  std::istringstream in(std::move(text));

  CsvColumns out;
  out.names = required;
  out.names.insert(out.names.end(), spec.optional.begin(), spec.optional.end());
  out.columns.assign(out.names.size(), {});
  out.positions.assign(out.names.size(), 0);
  std::size_t time_index = out.names.size();  // none
  for (std::size_t r = 0; r < out.names.size(); ++r)
    if (out.names[r] == spec.time_column) time_index = r;
  // The position of each column in the row; absent optional ones are skipped.
  std::vector<std::size_t> index(out.names.size(), 0);
  std::vector<std::size_t> read;  // the names (their indices) the rows hold
  std::size_t header_cells = 0;
  bool have_header = false;

  std::string line;
  std::size_t line_no = 0;
  double previous_t = 0.0;
  std::size_t previous_line = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (is_skipped(line)) continue;
    const std::vector<std::string> cells = split_cells(line);
    if (!have_header) {
      have_header = true;
      header_cells = cells.size();
      for (std::size_t r = 0; r < out.names.size(); ++r) {
        std::size_t found = cells.size();
        for (std::size_t c = 0; c < cells.size(); ++c) {
          if (cells[c] != out.names[r]) continue;
          if (found != cells.size())
            throw InputError(path + ": line " + std::to_string(line_no) + ", column " +
                             std::to_string(c + 1) + ": column '" + out.names[r] +
                             "' appears twice in the header (first in column " +
                             std::to_string(found + 1) + ")");
          found = c;
        }
        if (found == cells.size() && r >= required.size()) continue;  // optional, absent
        if (found == cells.size()) {
          // Say what the header should hold and what it holds (no column
          // number: the missing name is in no column).
          std::string expected, got;
          for (const auto& n : required) expected += (expected.empty() ? "" : ", ") + n;
          for (const auto& c : cells) got += (got.empty() ? "" : ", ") + c;
          throw InputError(path + ": line " + std::to_string(line_no) + ": missing column '" +
                           required[r] + "' in the header: expected the columns " + expected +
                           " (in any order, others ignored), got " + std::to_string(cells.size()) +
                           " columns: " + io::one_line(got, 120));
        }
        index[r] = found;
        out.positions[r] = found + 1;
        read.push_back(r);
      }
      continue;
    }
    if (out.lines.size() >= spec.max_rows)
      throw InputError(path + ": line " + std::to_string(line_no) + ": more than " +
                       std::to_string(spec.max_rows) + " rows" +
                       (spec.max_rows_reason.empty() ? "" : " (" + spec.max_rows_reason + ")"));
    // A row longer than the header has cells no column names (a shifted or
    // merged row): refused, not read by position.
    if (cells.size() > header_cells)
      throw InputError(path + ": line " + std::to_string(line_no) + ": expected " +
                       std::to_string(header_cells) + " cells (as in the header), got " +
                       std::to_string(cells.size()));
    for (const std::size_t r : read) {
      const std::size_t c = index[r];
      if (c >= cells.size())
        throw InputError(where(path, line_no, c + 1, out.names[r]) +
                         ": missing cell (the row has " + std::to_string(cells.size()) +
                         " cells, the header " + std::to_string(header_cells) + ")");
      const std::string& cell = cells[c];
      double value = 0.0;
      const char* first = cell.data();
      const char* last = first + cell.size();
      if (!cell.empty() && *first == '+') ++first;
      const auto [ptr, ec] = std::from_chars(first, last, value);
      if (cell.empty() || ec != std::errc() || ptr != last)
        throw InputError(where(path, line_no, c + 1, out.names[r]) + ": expected a number, got '" +
                         io::one_line(cell, 60) + "'");
      if (!std::isfinite(value))
        throw InputError(where(path, line_no, c + 1, out.names[r]) +
                         ": expected a finite number, got '" + io::one_line(cell, 60) + "'");
      if (r == time_index) {
        if (!out.lines.empty() && !(value > previous_t)) {
          std::ostringstream msg;
          msg.precision(17);
          msg << where(path, line_no, c + 1, out.names[r])
              << ": time must be strictly increasing, got " << value << " after " << previous_t
              << " (line " << previous_line << ")";
          throw InputError(msg.str());
        }
        previous_t = value;
        previous_line = line_no;
      }
      out.columns[r].push_back(value);
    }
    out.lines.push_back(line_no);
  }
  if (!have_header)
    throw InputError(path + ": line " + std::to_string(line_no + 1) +
                     ", column 1: no header row (the file has no data lines)");
  if (out.lines.size() < min_rows)
    throw InputError(path + ": line " + std::to_string(line_no + 1) +
                     ", column 1: too few samples: " + std::to_string(out.lines.size()) +
                     " rows, need at least " + std::to_string(min_rows));
  return out;
}

}  // namespace formtune
