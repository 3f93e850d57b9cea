// Checks shared by the report tests: a file's bytes, and how many series a
// gnuplot SVG holds (a report figure "holds the expected number of series").
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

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

/// A report's figure DIR/figures/STEM.{svg,png}: an SVG with `series`
/// series, a real PNG, and the report's markdown `md` linking it.
inline void expect_figure(const std::filesystem::path& dir, const std::string& stem, int series,
                          const std::string& md) {
  const std::string svg = read_bytes(dir / "figures" / (stem + ".svg"));
  EXPECT_THAT(svg, ::testing::StartsWith("<?xml")) << stem;
  EXPECT_EQ(svg_series(svg), series) << stem;
  const std::string png = read_bytes(dir / "figures" / (stem + ".png"));
  ASSERT_GT(png.size(), 1000u) << stem;
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << stem;
  EXPECT_THAT(md, ::testing::HasSubstr("figures/" + stem + ".svg"));
}

}  // namespace formtune::testing
