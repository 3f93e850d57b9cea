// The history files of `tune` and `sweep` (docs/formats.md §7): one module
// writes, fingerprints, reads, verifies and commits both.
//
// A history is CSV: a header line, a fingerprint line
//
//   # formtune <kind> history v1 fingerprint=<16 hex digits>
//
// (a 64-bit FNV-1a hash of a canonical text of everything that decides the
// results), then one row per finished evaluation or simulation, each
// flushed to the file as soon as it is complete.
//
// Writing (HistoryLog): the lock `<path>.lock` is taken first (a second
// process on the same history is refused, exit 2). The header, the
// fingerprint and any rows replayed from a resumed history go to a temporary
// file beside `path`; the temporary replaces `path` (rename) when the first
// new row is complete, and further rows are appended to it. Killed (SIGINT
// or SIGKILL) or failing before that, the old file is whole; after it, a
// killed run leaves at most a torn last line, which the reader drops. A run
// that adds no new row leaves the old file as it was. Every write is checked:
// a failed one is a RunFailure naming the file (exit 1).
//
// Reading (read_history): at most io::kMaxHistoryFileBytes; the header must
// be exactly the expected one and the fingerprint the expected one
// (InputError otherwise, exit 2); a torn last line is dropped.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/models/number_text.hpp"

namespace formtune::tuning {

/// Strict parsers: the whole field, decimal (from_chars); false otherwise.
bool parse_number_field(std::string_view text, double& out);
bool parse_integer_field(std::string_view text, long& out);
bool parse_integer_field(std::string_view text, int& out);

/// A CSV field, quoted ("" for a quote) when it holds a comma, a quote or a
/// line break; line breaks inside are written as spaces (a row is one line).
std::string csv_field(const std::string& text, bool always_quote = false);
/// Splits one CSV line; false if a quote is left open.
bool split_csv_line(const std::string& line, std::vector<std::string>& fields);

/// 16 lower-case hex digits of the 64-bit FNV-1a hash of `text`.
std::string fnv1a_hex(std::string_view text);

/// What a kind of history looks like.
struct HistoryFormat {
  std::string kind;           ///< "tune" or "sweep": in the fingerprint line
  std::string noun;           ///< "tuning" or "sweep": in messages
  std::string corrupt_label;  ///< "history" or "sweep history": "corrupt <label>: …"
  std::string header;         ///< the exact first line
  std::string family_prefix;  ///< a header of the same kind for another problem starts so
  std::string fingerprint_prefix() const;  ///< "# formtune <kind> history v1 fingerprint="
};

/// A history read back: its rows as lines, with their 1-based line numbers.
struct HistoryText {
  std::string path;
  std::vector<std::string> rows;
  std::vector<int> lines;
  bool torn_last_line = false;
};

/// Reads and checks a history (header, fingerprint). Throws InputError.
HistoryText read_history(const std::string& path, const HistoryFormat& format,
                         const std::string& fingerprint);

/// "<path>:<line>: corrupt <kind> history: <why>".
InputError corrupt_history(const HistoryText& text, std::size_t row, const HistoryFormat& format,
                           const std::string& why);

/// A history being written (see the top of this file).
class HistoryLog {
 public:
  /// Takes the lock, writes the header and fingerprint lines to the
  /// temporary. Throws InputError (lock held, path not writable).
  HistoryLog(const std::string& path, const HistoryFormat& format, const std::string& fingerprint);
  ~HistoryLog();
  HistoryLog(const HistoryLog&) = delete;
  HistoryLog& operator=(const HistoryLog&) = delete;

  /// A row taken over from the resumed history (not new: no publish).
  void append_replayed(const std::string& row);
  /// A new row: written and flushed; the first one publishes the file.
  void append(const std::string& row);
  /// At the end of a run: publishes if new rows were written (and closes
  /// with every check), else leaves the old file untouched — unless
  /// `keep_replayed` (the history goes to another file than the one resumed,
  /// which then receives the replayed rows).
  void finish(bool keep_replayed = false);
  const std::string& path() const { return path_; }
  /// Whether the file at path() holds this run's rows.
  bool published() const { return file_.published(); }

 private:
  std::string path_;
  io::FileLock lock_;
  io::AtomicFile file_;
  bool finished_ = false;
};

}  // namespace formtune::tuning
