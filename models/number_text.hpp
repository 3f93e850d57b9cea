// Numbers as text in every file and message formtune writes: the shortest
// text that reads back as the same double (0.3, not 0.29999999999999999), so
// a value written and read again is the value (a tuned gain simulates to the
// tuned cost exactly). One function for every writer and message.
#pragma once

#include <charconv>
#include <cmath>
#include <string>

namespace formtune {

/// std::to_chars' shortest round-trip form; "nan", "inf" and "-inf" for the
/// non-finite values (a NaN of either sign is "nan").
inline std::string number_text(double value) {
  if (std::isnan(value)) return "nan";
  char buffer[64];  // the longest shortest form of a double is 24 characters
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

/// The same digits in %g's layout (fixed down to 1e-4: -0.0004, not -4e-04),
/// for the files people read and edit by hand (controller files).
inline std::string general_number_text(double value) {
  if (std::isnan(value)) return "nan";
  char buffer[64];
  const auto result =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general);
  return std::string(buffer, result.ptr);
}

}  // namespace formtune
