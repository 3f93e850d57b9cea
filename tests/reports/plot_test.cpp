// The figures read at a glance: one legend per figure (each title once,
// markers once), the same title in the same colour in every panel, six
// distinct cascade colours, bar charts from zero. Checked on the gnuplot
// script render_figure writes and on the SVG it draws.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>

#include "formtune/reports/plot.hpp"
#include "formtune/reports/reproduce_report.hpp"
#include "fixtures/report_checks.hpp"

namespace formtune {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

/// How often `needle` occurs in `text`.
int count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1))
    ++n;
  return n;
}

/// The SVG part of a script (render_figure writes the SVG's, then the PNG's).
std::string svg_script(const fs::path& stem) {
  const std::string gp = formtune::testing::read_bytes(stem.string() + ".gp");
  return gp.substr(0, gp.find("set terminal pngcairo"));
}

PlotSeries series(const std::string& title, double slope) {
  PlotSeries s;
  s.title = title;
  s.x = {0, 1, 2};
  s.y = {0, slope, 2 * slope};
  return s;
}

TEST(PlotTest, OneLegendEntryPerTitleAndMarkerAcrossPanels) {
  ASSERT_TRUE(gnuplot_available());
  Figure fig;
  fig.title = "three panels";
  fig.columns = 2;
  for (int p = 0; p < 3; ++p) {
    PlotPanel panel;
    panel.title = "panel " + std::to_string(p);
    panel.series = {series("a", 1), series("b", 2)};
    if (p == 2) panel.series.push_back(series("only in the last panel", 3));
    panel.vertical_markers = {0.5, 1.5};  // two markers, one legend entry
    panel.marker_label = "stage start";
    fig.panels.push_back(panel);
  }
  const fs::path stem =
      fs::temp_directory_path() / ("formtune-plot-key-" + std::to_string(::getpid()));
  render_figure(fig, stem);
  const std::string gp = svg_script(stem);
  EXPECT_EQ(count(gp, "title 'a'"), 1);
  EXPECT_EQ(count(gp, "title 'b'"), 1);
  EXPECT_EQ(count(gp, "title 'stage start'"), 1);
  // First seen in the third panel: the one legend (drawn with the first
  // panel) holds it as an empty series.
  EXPECT_THAT(gp, HasSubstr("NaN with lines lc rgb '" + std::string(plot_color(2)) +
                            "' title 'only in the last panel'"));
  EXPECT_EQ(count(gp, "set key at screen"), 1);
  EXPECT_EQ(count(gp, "unset key"), 2);
  // The same title has the same colour in every panel.
  EXPECT_EQ(count(gp, "with lines lc rgb '" + std::string(plot_color(0)) + "'"), 3);
  EXPECT_EQ(count(gp, "with lines lc rgb '" + std::string(plot_color(1)) + "'"), 3);
  // Series: 2 + 2 + 3 curves, 6 markers and the empty legend series.
  EXPECT_EQ(formtune::testing::svg_series(formtune::testing::read_bytes(stem.string() + ".svg")),
            7 + 6 + 1);
  for (const char* ext : {".dat", ".gp", ".svg", ".png"}) fs::remove(stem.string() + ext);
}

TEST(PlotTest, SixDistinctCascadeColoursWithoutYellow) {
  std::set<std::string> colors;
  for (const auto name : kCascadeNames) colors.insert(cascade_color(std::string(name)));
  EXPECT_EQ(colors.size(), 6u);
  EXPECT_EQ(colors.count("#F0E442"), 0u);  // Okabe–Ito's pale yellow
  EXPECT_EQ(cascade_color("pd"), plot_color(0));
  EXPECT_EQ(cascade_color("smc-di"), plot_color(5));
  EXPECT_EQ(std::string(plot_color(6)), plot_color(0));  // cycles
}

TEST(PlotTest, BarChartsStartAtZeroAndLabelsAreDrawn) {
  ASSERT_TRUE(gnuplot_available());
  Figure fig;
  fig.title = "bars";
  PlotPanel panel;
  panel.y_from_zero = true;
  panel.box_width = 0.4;
  PlotSeries bars = series("cost", 0.1);
  bars.y = {1.6, 1.7, 1.65};  // autoscaled, the axis would start near 1.6
  bars.style = "boxes fs solid 0.6";
  PlotSeries values = bars;
  values.title.clear();
  values.style = "labels center offset 0,0.8";
  values.labels = {"1.6", "1.7", "1.65"};
  panel.series = {bars, values};
  fig.panels.push_back(panel);
  const fs::path stem =
      fs::temp_directory_path() / ("formtune-plot-bars-" + std::to_string(::getpid()));
  render_figure(fig, stem);
  const std::string gp = svg_script(stem);
  EXPECT_THAT(gp, HasSubstr("set yrange [0:*]"));
  EXPECT_THAT(gp, HasSubstr("using 1:2:3 with labels center offset 0,0.8 notitle"));
  EXPECT_THAT(formtune::testing::read_bytes(stem.string() + ".dat"), HasSubstr("1 1.7 \"1.7\""));
  const std::string svg = formtune::testing::read_bytes(stem.string() + ".svg");
  EXPECT_THAT(svg, HasSubstr(">1.65<"));  // the label is drawn
  EXPECT_EQ(formtune::testing::svg_series(svg), 2);
  for (const char* ext : {".dat", ".gp", ".svg", ".png"}) fs::remove(stem.string() + ext);
}

}  // namespace
}  // namespace formtune
