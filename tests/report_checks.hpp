// Checks shared by the report tests: a file's bytes, and how many series a
// gnuplot SVG holds (a report figure "holds the expected number of series").
#pragma once

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace formtune::testing {

inline std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// gnuplot's SVG terminal writes a <g id="gnuplot_plot_<n><panel letter>">
/// group per series (twice when an opaque key is redrawn over it): the
/// distinct ids count the series, titled or not, of every panel.
inline int svg_series(const std::string& svg) {
  std::set<std::string> ids;
  const std::string open = "<g id=\"gnuplot_plot_";
  for (std::size_t at = svg.find(open); at != std::string::npos; at = svg.find(open, at + 1)) {
    const std::size_t from = at + open.size();
    ids.insert(svg.substr(from, svg.find('"', from) - from));
  }
  return static_cast<int>(ids.size());
}

}  // namespace formtune::testing
