// The two tiers of error (STYLE.md §5): exceptions for what a user gave us,
// assertions for our own invariants. Libraries throw; only the program prints
// and chooses the exit status.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

namespace formtune {

/// A message made safe for one line: control bytes as \xNN (a UTF-8 byte
/// order mark as "\xEF\xBB\xBF"), at most `max_chars` characters (then "…").
/// Idempotent, so a message may pass through it more than once.
inline std::string one_line(std::string_view text, std::size_t max_chars = 400) {
  std::string out;
  std::size_t shown = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (shown >= max_chars && (c & 0xC0) != 0x80) {  // never inside a UTF-8 sequence
      out += "…";
      break;
    }
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    } else if (c == 0xEF && i + 2 < text.size() &&
               static_cast<unsigned char>(text[i + 1]) == 0xBB &&
               static_cast<unsigned char>(text[i + 2]) == 0xBF) {
      out += "\\xEF\\xBB\\xBF";  // an invisible byte order mark
      i += 2;
    } else {
      out += static_cast<char>(c);
    }
    if ((c & 0xC0) != 0x80) ++shown;
  }
  return out;
}

/// The longest message an error carries (the program shortens it further to
/// one line of stderr): a 5 MB scalar never becomes a 5 MB message.
inline constexpr std::size_t kMaxErrorMessageChars = 2000;

/// Bad input: a file, a key or a value that breaks the contract (docs/formats.md §1, §4).
/// The message is one line naming the file, the key path (or line and column)
/// and what was expected. The program exits with status 2.
class InputError : public std::runtime_error {
 public:
  /// Whatever text the message quotes from the input, it stays one line.
  explicit InputError(const std::string& message)
      : std::runtime_error(one_line(message, kMaxErrorMessageChars)) {}
};

/// A run that failed numerically (integrator failure, degenerate formation):
/// the message says when and why. The program exits with status 1.
class RunFailure : public std::runtime_error {
 public:
  explicit RunFailure(const std::string& message)
      : std::runtime_error(one_line(message, kMaxErrorMessageChars)) {}
};

}  // namespace formtune
