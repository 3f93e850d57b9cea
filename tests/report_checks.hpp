// Checks shared by the report tests: a file's bytes, and how many series a
// gnuplot SVG holds (a report figure "holds the expected number of series").
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace formtune::testing {

inline std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// gnuplot's SVG terminal writes two <g id="gnuplot_plot_…"> groups per
/// series (the curve and its legend entry).
inline int svg_series(const std::string& svg) {
  int n = 0;
  for (std::size_t at = svg.find("<g id=\"gnuplot_plot_"); at != std::string::npos;
       at = svg.find("<g id=\"gnuplot_plot_", at + 1))
    ++n;
  return n / 2;
}

}  // namespace formtune::testing
