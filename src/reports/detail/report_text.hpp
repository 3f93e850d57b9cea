// Numbers as the identification report writes them in its tables and in its
// figures' titles (one definition for both, so a value reads the same in a
// table and on the figure beside it).
#pragma once

#include <iomanip>
#include <optional>
#include <sstream>
#include <string>

namespace formtune::detail {

/// `precision` significant digits (iostream's default notation).
inline std::string num(double v, int precision = 6) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

/// A percentage with two decimals, "n/a" where there is none.
inline std::string pct(const std::optional<double>& v) {
  if (!v) return "n/a";
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << *v << " %";
  return s.str();
}

}  // namespace formtune::detail
