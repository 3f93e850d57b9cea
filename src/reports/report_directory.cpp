#include "formtune/reports/report_directory.hpp"

#include <system_error>

#include "formtune/models/errors.hpp"

namespace formtune {

void create_report_directories(const std::filesystem::path& dir,
                               std::initializer_list<const char*> subfolders) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  for (const char* sub : subfolders)
    if (!ec) std::filesystem::create_directories(dir / sub, ec);
  if (ec) throw InputError(dir.string() + ": cannot create the directory (" + ec.message() + ")");
}

}  // namespace formtune
