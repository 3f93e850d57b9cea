#include "formtune/formats/pose_log_file.hpp"

#include <ostream>
#include <sstream>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/identification_log.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/formats/csv.hpp"

namespace formtune {
namespace {

// Whether the header row (the first line that is not blank or a comment) of
// the CSV text names `column`.
bool header_has(const std::string& text, const std::string& column) {
  std::istringstream in(text);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 BOM
    first = false;
    const auto start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#') continue;
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) {
      const auto b = cell.find_first_not_of(" \t\r"), e = cell.find_last_not_of(" \t\r");
      if (b != std::string::npos && cell.substr(b, e - b + 1) == column) return true;
    }
    return false;
  }
  return false;
}

}  // namespace

PoseLog read_pose_log(const std::string& path) {
  CsvColumns table = read_csv_columns(path, {"t", "x", "y", "psi"}, kMinLogSamples);
  PoseLog p;
  p.source = path;
  p.t = std::move(table.columns[0]);
  p.x = std::move(table.columns[1]);
  p.y = std::move(table.columns[2]);
  p.psi = std::move(table.columns[3]);
  return p;
}

void write_pose_log(std::ostream& out, const PoseLog& poses,
                    const std::vector<std::string>& comments) {
  for (const auto& c : comments) put_comment_line(out, c);
  out << "t,x,y,psi\n";
  for (std::size_t k = 0; k < poses.size(); ++k) {
    put_csv_numbers(out, {poses.t[k], poses.x[k], poses.y[k], poses.psi[k]});
    out << '\n';
  }
}

void write_segmented_log(std::ostream& out, const std::vector<IdentificationLog>& segments,
                         const std::vector<std::string>& comments) {
  for (const auto& c : comments) put_comment_line(out, c);
  out << "t,u_ref,w_ref,u,w,segment\n";
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const IdentificationLog& log = segments[s];
    for (std::size_t k = 0; k < log.size(); ++k) {
      put_csv_numbers(out, {log.t[k], log.u_ref[k], log.w_ref[k], log.u[k], log.w[k]});
      out << ',' << s + 1 << '\n';
    }
  }
}

std::vector<IdentificationLog> read_identification_logs(const std::string& path) {
  // One read, through the bounded reader (a FIFO, a device or a file over
  // io::kMaxCsvFileBytes refused) before the header is looked at.
  std::string text = io::read_input_file(path, io::kMaxCsvFileBytes, "CSV log");
  if (!header_has(text, "segment")) return {parse_identification_log(path, std::move(text))};
  CsvColumns table = parse_csv_columns(
      path, std::move(text), {"t", "u_ref", "w_ref", "u", "w", "segment"}, kMinLogSamples);
  std::vector<IdentificationLog> out;
  const auto& seg = table.columns[5];
  for (std::size_t k = 0; k < seg.size(); ++k) {
    if (k > 0 && seg[k] < seg[k - 1])
      throw InputError(path + ": line " + std::to_string(table.lines[k]) +
                       " (segment): segments must not decrease, got " + std::to_string(seg[k]) +
                       " after " + std::to_string(seg[k - 1]));
    if (k == 0 || seg[k] != seg[k - 1]) {
      std::ostringstream name;
      name << path << "#" << seg[k];
      out.push_back({});
      out.back().source = name.str();
    }
    IdentificationLog& log = out.back();
    log.t.push_back(table.columns[0][k]);
    log.u_ref.push_back(table.columns[1][k]);
    log.w_ref.push_back(table.columns[2][k]);
    log.u.push_back(table.columns[3][k]);
    log.w.push_back(table.columns[4][k]);
  }
  for (const auto& log : out)
    if (log.size() < kMinLogSamples)
      throw InputError(log.source +
                       ": too few samples in the segment: " + std::to_string(log.size()) +
                       ", need at least " + std::to_string(kMinLogSamples));
  return out;
}

}  // namespace formtune
