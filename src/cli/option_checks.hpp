// Checks of option values with one short message each, e.g.
//   --threads: expected a whole number >= 1, got '0'
// (CLI11's PositiveNumber, NonNegativeNumber and Range print the whole range
// of a double, and its integer conversion clamps -1 or 2^64 to 2^64 - 1).
// CLI11 runs a check on the text before converting it, and prefixes the
// message with the option's name.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "formtune/models/errors.hpp"

namespace formtune::cli {

namespace detail {

/// The text as a finite number, or false (the whole text must be one).
inline bool finite_number(const std::string& text, double& value) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(value);
}

/// A short form of a bound: 0, 1, 0.999999, 1e+06.
inline std::string bound_text(double v) {
  std::ostringstream s;
  s.precision(15);
  s << v;
  return s.str();
}

}  // namespace detail

/// A finite number > bound.
inline CLI::Validator number_above(double bound) {
  const std::string expected = "expected a number > " + detail::bound_text(bound);
  return CLI::Validator(
      [bound, expected](std::string& text) -> std::string {
        double v = 0.0;
        if (!detail::finite_number(text, v) || !(v > bound))
          return expected + ", got '" + text + "'";
        return {};
      },
      "NUMBER > " + detail::bound_text(bound));
}

/// A finite number >= bound.
inline CLI::Validator number_at_least(double bound) {
  const std::string expected = "expected a number >= " + detail::bound_text(bound);
  return CLI::Validator(
      [bound, expected](std::string& text) -> std::string {
        double v = 0.0;
        if (!detail::finite_number(text, v) || !(v >= bound))
          return expected + ", got '" + text + "'";
        return {};
      },
      "NUMBER >= " + detail::bound_text(bound));
}

/// A finite number in [low, high).
inline CLI::Validator number_in_half_open(double low, double high) {
  const std::string range = "[" + detail::bound_text(low) + ", " + detail::bound_text(high) + ")";
  return CLI::Validator(
      [low, high, range](std::string& text) -> std::string {
        double v = 0.0;
        if (!detail::finite_number(text, v) || !(v >= low && v < high))
          return "expected a number in " + range + ", got '" + text + "'";
        return {};
      },
      "NUMBER in " + range);
}

/// A whole number written in digits (an optional '+') in [low, high], read
/// exactly: nothing is rounded or clamped. With `high` the largest int the
/// message gives only the lower bound when the value is below it.
inline CLI::Validator whole_number_in(std::uint64_t low, std::uint64_t high) {
  return CLI::Validator(
      [low, high](std::string& text) -> std::string {
        std::string digits = text;
        if (!digits.empty() && digits.front() == '+') digits.erase(0, 1);
        bool ok = !digits.empty() && digits.find_first_not_of("0123456789") == std::string::npos;
        std::uint64_t v = 0;
        bool too_big = false;
        for (std::size_t i = 0; ok && i < digits.size(); ++i) {
          const std::uint64_t d = static_cast<std::uint64_t>(digits[i] - '0');
          if (v > (std::numeric_limits<std::uint64_t>::max() - d) / 10) {
            too_big = true;
            break;
          }
          v = v * 10 + d;
        }
        too_big = too_big || (ok && v > high);
        if (ok && !too_big && v >= low) return {};
        const std::string got = ", got '" + text + "'";
        if (too_big || high != static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
          return "expected a whole number in [" + std::to_string(low) + ", " +
                 std::to_string(high) + "]" + got;
        return "expected a whole number >= " + std::to_string(low) + got;
      },
      "INT in [" + std::to_string(low) + ", " + std::to_string(high) + "]");
}

/// A whole number >= low that fits an int.
inline CLI::Validator whole_number_at_least(int low) {
  return whole_number_in(static_cast<std::uint64_t>(low),
                         static_cast<std::uint64_t>(std::numeric_limits<int>::max()));
}

/// A comma-separated list from each of an option's arguments: every item
/// must be non-empty ("pd,,smc" is refused, not read as pd,smc).
inline std::vector<std::string> split_list(const std::string& option,
                                           const std::vector<std::string>& arguments) {
  std::vector<std::string> items;
  for (const std::string& argument : arguments) {
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = argument.find(',', start);
      const std::string item =
          argument.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (item.empty())
        throw InputError(option + ": expected a comma-separated list without empty items, got '" +
                         argument + "'");
      items.push_back(item);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  return items;
}

}  // namespace formtune::cli
