#include "formtune/formats/identification_log.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/formats/csv.hpp"

namespace formtune {

IdentificationLog read_identification_log(const std::string& path) {
  return parse_identification_log(path, io::read_input_file(path, io::kMaxCsvFileBytes, "CSV log"));
}

IdentificationLog parse_identification_log(const std::string& path, std::string text) {
  CsvColumns table =
      parse_csv_columns(path, std::move(text), {"t", "u_ref", "w_ref", "u", "w"}, kMinLogSamples);
  IdentificationLog log;
  log.source = path;
  log.t = std::move(table.columns[0]);
  log.u_ref = std::move(table.columns[1]);
  log.w_ref = std::move(table.columns[2]);
  log.u = std::move(table.columns[3]);
  log.w = std::move(table.columns[4]);
  return log;
}

CommandLog read_command_log(const std::string& path) {
  CsvColumns table = read_csv_columns(path, {"t", "u_ref", "w_ref"}, 2);
  CommandLog log;
  log.source = path;
  log.t = std::move(table.columns[0]);
  log.u_ref = std::move(table.columns[1]);
  log.w_ref = std::move(table.columns[2]);
  return log;
}

void write_identification_log(std::ostream& out, const IdentificationLog& log,
                              const std::vector<std::string>& comments) {
  for (const auto& c : comments) put_comment_line(out, c);
  out << "t,u_ref,w_ref,u,w\n";
  for (std::size_t k = 0; k < log.size(); ++k) {
    put_csv_numbers(out, {log.t[k], log.u_ref[k], log.w_ref[k], log.u[k], log.w[k]});
    out << '\n';
  }
}

}  // namespace formtune
