// Writing the numeric CSV files formtune makes (identification logs, pose
// logs, segmented logs): each value the shortest text that reads back as the
// same double, so a log written and read again is the same log.
#pragma once

#include <initializer_list>
#include <ostream>
#include <string_view>

#include "formtune/models/number_text.hpp"

namespace formtune {

/// The values separated by commas, without a line end (a row may go on).
inline void put_csv_numbers(std::ostream& out, std::initializer_list<double> values) {
  bool first = true;
  for (double v : values) {
    if (!first) out << ',';
    out << number_text(v);
    first = false;
  }
}

/// One comment line, "# TEXT\n", with a line break, carriage return or
/// other control character inside TEXT written as an escape (\n, \r,
/// \xHH) and a backslash as \\: the text (a path, a user's comment) cannot
/// end the comment early and leave a line that no reader accepts.
inline void put_comment_line(std::ostream& out, std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  out << "# ";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n')
      out << "\\n";
    else if (c == '\r')
      out << "\\r";
    else if (c == '\\')
      out << "\\\\";
    else if (u < 0x20 || u == 0x7f)
      out << "\\x" << kHex[u >> 4] << kHex[u & 0xf];
    else
      out << c;
  }
  out << '\n';
}

}  // namespace formtune
