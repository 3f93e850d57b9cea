// Figures drawn by gnuplot (Debian's gnuplot-nox): a figure is described as
// panels of named series; render_figure writes the data and a gnuplot script
// beside the outputs and runs gnuplot once per format (SVG and PNG). No
// plotting is done by hand here: this only says what to draw.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace formtune {

struct PlotSeries {
  std::string title;  ///< legend text; empty: no legend entry
  std::vector<double> x;
  std::vector<double> y;
  std::string style = "lines";  ///< a gnuplot "with" clause: lines, points, linespoints…
  /// "#rrggbb"; empty: the style's own "lc …" if it has one, else a colour of
  /// plot_color() given by the title (the same title, the same colour in every
  /// panel of a figure).
  std::string color;
  /// Text at each point (style "labels …"); empty: none.
  std::vector<std::string> labels;
};

/// Colour i (cycling) of the Okabe–Ito palette for colour-blind readers,
/// without its black (kept for references and markers) and its pale yellow:
/// blue, vermillion, bluish green, reddish purple, orange, sky blue.
const char* plot_color(int index);

struct PlotPanel {
  std::string title;
  std::string xlabel;  ///< with units, e.g. "t [s]"
  std::string ylabel;
  std::vector<PlotSeries> series;
  std::vector<double> vertical_markers;  ///< dashed vertical lines (e.g. the disturbance time)
  std::string marker_label;              ///< their legend text (one entry for all of them)
  bool equal_axes = false;               ///< same scale on x and y (paths)
  bool log_y = false;
  /// Named x tics at given positions (e.g. the bars of a bar chart); empty:
  /// gnuplot's numeric tics.
  std::vector<std::pair<double, std::string>> xtic_labels;
  double box_width = 0.0;    ///< width of "boxes" in x units; 0: gnuplot's default
  bool y_from_zero = false;  ///< the y axis starts at 0 (bar charts: a bar's length is its value)
};

/// A figure of one or more panels. Its legend is drawn once: each distinct
/// series title (and marker label) has one entry, in order of first
/// appearance — beside the panel of a one-panel figure, in a strip under the
/// title for several panels, whose series of the same title share one colour.
struct Figure {
  std::string title;
  std::vector<PlotPanel> panels;
  int columns = 1;
  int width_px = 1100;
  int height_px = 750;
};

/// Writes STEM.dat, STEM.gp and the figures STEM.svg and STEM.png. Throws
/// RunFailure if gnuplot is missing or fails (its message included); if
/// gnuplot was killed by SIGINT (Ctrl-C), raises SIGINT again in this
/// process and throws ReportInterrupted (report_directory.hpp).
void render_figure(const Figure& figure, const std::filesystem::path& stem);

/// Whether a gnuplot program is on the PATH.
bool gnuplot_available();

}  // namespace formtune
