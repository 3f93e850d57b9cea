// Writing the numeric CSV files formtune makes (identification logs, pose
// logs, segmented logs): each value the shortest text that reads back as the
// same double, so a log written and read again is the same log.
#pragma once

#include <initializer_list>
#include <ostream>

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

}  // namespace formtune
