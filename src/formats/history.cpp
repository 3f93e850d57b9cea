#include "formtune/formats/history.hpp"
#include "formtune/models/number_text.hpp"

#include <charconv>
#include <cmath>

namespace formtune::tuning {

bool parse_number_field(std::string_view s, double& out) {
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

namespace {
template <typename Int>
bool parse_int(std::string_view s, Int& out) {
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}
}  // namespace

bool parse_integer_field(std::string_view s, long& out) { return parse_int(s, out); }
bool parse_integer_field(std::string_view s, int& out) { return parse_int(s, out); }

std::string csv_field(const std::string& text, bool always_quote) {
  if (!always_quote && text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string q = "\"";
  for (char c : text) {
    if (c == '"')
      q += "\"\"";
    else if (c == '\n' || c == '\r')
      q += ' ';
    else
      q += c;
  }
  return q + "\"";
}

bool split_csv_line(const std::string& line, std::vector<std::string>& fields) {
  fields.assign(1, std::string());
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted && ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"';
      ++i;
    } else if (ch == '"') {
      quoted = !quoted;
    } else if (ch == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += ch;
    }
  }
  return !quoted;
}

std::string fnv1a_hex(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string HistoryFormat::fingerprint_prefix() const {
  return "# formtune " + kind + " history v1 fingerprint=";
}

HistoryText read_history(const std::string& path, const HistoryFormat& format,
                         const std::string& fingerprint) {
  const std::string text =
      io::read_input_file(path, io::kMaxHistoryFileBytes, "history file to resume from");
  HistoryText h;
  h.path = path;
  // Complete lines only: a last line without its newline is torn.
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos) {
      h.torn_last_line = true;
      break;
    }
    lines.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  const std::string& header = format.header;
  const std::string not_history = "not a formtune " + format.noun +
                                  " history (expected the header '" + io::one_line(header, 200) +
                                  "')";
  if (lines.empty()) {
    if (h.torn_last_line && header.rfind(text, 0) == 0) return h;  // killed while starting
    throw InputError(path + ": " + not_history);
  }
  if (lines[0] != header) {
    if (!format.family_prefix.empty() && lines[0].rfind(format.family_prefix, 0) == 0)
      throw InputError(path + ":1: the history belongs to another " + format.noun +
                       " problem (its columns are '" + io::one_line(lines[0], 120) +
                       "', this problem's '" + io::one_line(header, 120) + "')");
    throw InputError(path + ":1: " + not_history);
  }
  if (lines.size() < 2) return h;  // killed before the fingerprint was written
  const std::string prefix = format.fingerprint_prefix();
  if (lines[1].rfind(prefix, 0) != 0)
    throw InputError(path + ":2: corrupt " + format.corrupt_label +
                     ": expected the fingerprint line '" + prefix + "…'");
  if (lines[1] != prefix + fingerprint)
    throw InputError(path + ":2: the history belongs to another " + format.noun +
                     " problem (fingerprint " + io::one_line(lines[1].substr(prefix.size()), 40) +
                     ", this problem's is " + fingerprint + ")");
  for (std::size_t i = 2; i < lines.size(); ++i) {
    h.rows.push_back(std::move(lines[i]));
    h.lines.push_back(static_cast<int>(i) + 1);
  }
  return h;
}

InputError corrupt_history(const HistoryText& text, std::size_t row, const HistoryFormat& format,
                           const std::string& why) {
  return InputError(text.path + ":" + std::to_string(text.lines.at(row)) + ": corrupt " +
                    format.corrupt_label + ": " + io::one_line(why, 200));
}

HistoryLog::HistoryLog(const std::string& path, const HistoryFormat& format,
                       const std::string& fingerprint)
    : path_(path), lock_(path), file_(path, format.noun + " history") {
  file_.stream() << format.header << "\n" << format.fingerprint_prefix() << fingerprint << "\n";
}

HistoryLog::~HistoryLog() {
  if (!finished_) {
    // Interrupted by an exception: what is published stays (flushed row by
    // row); an unpublished temporary is removed by the file.
    try {
      if (file_.published()) file_.flush();
    } catch (...) {
    }
  }
}

void HistoryLog::append_replayed(const std::string& row) { file_.stream() << row << "\n"; }

void HistoryLog::append(const std::string& row) {
  file_.stream() << row << "\n";
  file_.flush();
  file_.publish();
}

void HistoryLog::finish(bool keep_replayed) {
  finished_ = true;
  if (file_.published() || keep_replayed)
    file_.commit();
  else
    file_.discard();
}

}  // namespace formtune::tuning
