#include "formtune/reports/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <map>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/csv.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/reports/report_directory.hpp"

namespace formtune {

namespace {

/// A gnuplot string literal: single quotes, with ' doubled. A text with a
/// control character (a line break in a path or a scenario's name) cannot be
/// single-quoted, since the line would end inside the string: it is
/// double-quoted instead, where gnuplot reads \n, \r, \t, \ooo escapes.
std::string quoted(const std::string& text) {
  const bool control = std::any_of(text.begin(), text.end(), [](char c) {
    return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
  });
  if (control) {
    std::ostringstream out;
    out << '"';
    for (const char c : text) {
      const auto u = static_cast<unsigned char>(c);
      if (c == '"' || c == '\\')
        out << '\\' << c;
      else if (c == '\n')
        out << "\\n";
      else if (c == '\r')
        out << "\\r";
      else if (c == '\t')
        out << "\\t";
      else if (u < 0x20 || u == 0x7f)
        out << '\\' << static_cast<char>('0' + (u >> 6)) << static_cast<char>('0' + ((u >> 3) & 7))
            << static_cast<char>('0' + (u & 7));
      else
        out << c;
    }
    out << '"';
    return out.str();
  }
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

/// A shell word: single quotes, with ' closed, escaped and reopened.
std::string shell_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

constexpr const char* kMarkerStyle = "lines dt 2 lw 1.5 lc rgb 'black'";

std::string marker_title(const PlotPanel& panel) {
  return panel.marker_label.empty() ? std::string("marker") : panel.marker_label;
}

/// One legend entry per distinct title, in order of first appearance, and
/// the palette colour of each title that has no colour of its own.
struct Legend {
  std::vector<std::string> titles;
  std::vector<std::string> styles;  ///< the first series' "with" clause, colour included
  std::map<std::string, std::string> palette_color;

  void add(const std::string& title, const std::string& style) {
    if (title.empty() || std::find(titles.begin(), titles.end(), title) != titles.end()) return;
    titles.push_back(title);
    styles.push_back(style);
  }
};

bool has_own_color(const PlotSeries& s) {
  return !s.color.empty() || s.style.find("lc ") != std::string::npos;
}

/// The series' "with" clause with its colour.
std::string with_clause(const PlotSeries& s, const Legend& legend) {
  const std::string color = [&] {
    if (!s.color.empty() || s.style.find("lc ") != std::string::npos) return s.color;
    const auto it = legend.palette_color.find(s.title);
    return it != legend.palette_color.end() ? it->second : std::string();
  }();
  return s.style + (color.empty() ? std::string() : " lc rgb " + quoted(color));
}

Legend legend_of(const Figure& fig) {
  Legend legend;
  int next = 0;
  for (const PlotPanel& panel : fig.panels)
    for (const PlotSeries& s : panel.series)
      if (!s.title.empty() && !has_own_color(s) && !legend.palette_color.count(s.title))
        legend.palette_color[s.title] = plot_color(next++);
  for (const PlotPanel& panel : fig.panels) {
    for (const PlotSeries& s : panel.series) legend.add(s.title, with_clause(s, legend));
    if (!panel.vertical_markers.empty()) legend.add(marker_title(panel), kMarkerStyle);
  }
  return legend;
}

std::string script_for(const Figure& fig, const std::filesystem::path& data,
                       const std::string& terminal, const std::filesystem::path& output) {
  std::ostringstream gp;
  gp << "set terminal " << terminal << " size " << fig.width_px << "," << fig.height_px
     << " noenhanced font 'Sans,10'\n";
  gp << "set output " << quoted(output.string()) << "\n";
  gp << "set encoding utf8\nset grid\n";
  const Legend legend = legend_of(fig);
  const bool shared_key = fig.panels.size() > 1;
  // The key's text is left-aligned after its sample, with a character to
  // spare: gnuplot sizes the box from a character count, not the font.
  const std::string key_style = "box opaque Left reverse width 1";
  std::size_t longest = 0;
  for (const auto& t : legend.titles) longest = std::max(longest, t.size());
  // Several panels: the title, then one legend strip across the figure, then
  // the panels on a grid (placed by hand: gnuplot's layout leaves no room
  // for the strip).
  const double title_px = fig.title.empty() ? 0.0 : 34.0;
  // gnuplot gives every column of the key the width of the longest entry:
  // about (characters + sample + spacing) × 9 px at this font.
  const int entry_px = static_cast<int>(longest + 7) * 9;
  const int per_row = std::max(1, std::min<int>(static_cast<int>(legend.titles.size()),
                                                (fig.width_px - 40) / std::max(entry_px, 1)));
  const int key_rows =
      legend.titles.empty() ? 0 : static_cast<int>((legend.titles.size() + per_row - 1) / per_row);
  const double key_px = shared_key && key_rows > 0 ? 18.0 * key_rows + 14.0 : 0.0;
  const double top = 1.0 - (title_px + key_px) / fig.height_px;
  const int columns = std::max(1, fig.columns);
  const int rows = static_cast<int>((fig.panels.size() + columns - 1) / columns);
  gp << "set multiplot " << (shared_key ? "" : "layout 1,1 ") << "title " << quoted(fig.title)
     << " font 'Sans,12'\n";
  if (!shared_key) gp << "set key outside right top " << key_style << "\n";

  int block = 0;
  std::vector<std::string> shown;  // titles already in the legend
  auto first_time = [&](const std::string& title) {
    if (title.empty() || std::find(shown.begin(), shown.end(), title) != shown.end()) return false;
    shown.push_back(title);
    return true;
  };
  for (std::size_t p = 0; p < fig.panels.size(); ++p) {
    const PlotPanel& panel = fig.panels[p];
    if (shared_key) {
      const double w = 1.0 / columns, h = top / rows;
      const int r = static_cast<int>(p) / columns, c = static_cast<int>(p) % columns;
      gp << "set origin " << c * w << "," << top - (r + 1) * h << "\nset size " << w << "," << h
         << "\n";
      if (p == 0)
        // Filled column by column, key_rows rows (a horizontal key would be
        // wrapped to the width of this one panel).
        gp << "set key at screen 0.5," << 1.0 - title_px / fig.height_px
           << " center top vertical maxrows " << key_rows << " " << key_style << "\n";
      else
        gp << "unset key\n";
    }
    gp << "set title " << quoted(panel.title) << "\n";
    gp << "set xlabel " << quoted(panel.xlabel) << "\nset ylabel " << quoted(panel.ylabel) << "\n";
    gp << (panel.equal_axes ? "set size ratio -1\n" : "set size noratio\n");
    if (panel.equal_axes) {
      // A square window around the data: a long thin path would otherwise
      // get a sliver of a panel with its tic labels run together.
      double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
      for (const PlotSeries& s : panel.series)
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
          if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
            x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]), y0 = std::min(y0, s.y[i]),
            y1 = std::max(y1, s.y[i]);
      if (x0 <= x1 && y0 <= y1) {
        const double half = 0.55 * std::max({x1 - x0, y1 - y0, 1e-9});
        const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
        gp << "set xrange [" << cx - half << ":" << cx + half << "]\nset yrange [" << cy - half
           << ":" << cy + half << "]\n";
      }
    }
    // Log axes: tics as 0.001, 0.01, 1e-05 rather than gnuplot's 0.0000100.
    gp << (panel.log_y ? "set logscale y\nset format y '%g'\n"
                       : "unset logscale y\nset format y\n");
    if (panel.y_from_zero && !panel.log_y) gp << "set yrange [0:*]\n";
    if (!panel.xtic_labels.empty()) {
      gp << "set xtics (";
      for (std::size_t i = 0; i < panel.xtic_labels.size(); ++i)
        gp << (i ? ", " : "") << quoted(panel.xtic_labels[i].second) << " "
           << panel.xtic_labels[i].first;
      gp << ")\n";
    }
    if (panel.box_width > 0.0) gp << "set boxwidth " << panel.box_width << " absolute\n";
    gp << "plot ";
    bool first = true;
    auto title_clause = [&](const std::string& title) {
      return first_time(title) ? " title " + quoted(title) : std::string(" notitle");
    };
    for (const PlotSeries& s : panel.series) {
      gp << (first ? "" : ", ") << quoted(data.string()) << " index " << block++ << " using "
         << (s.labels.empty() ? "1:2" : "1:2:3") << " with " << with_clause(s, legend)
         << title_clause(s.title);
      first = false;
    }
    for (std::size_t m = 0; m < panel.vertical_markers.size(); ++m) {
      // A marker is a data series of its own so that it has a legend entry.
      gp << (first ? "" : ", ") << quoted(data.string()) << " index " << block++
         << " using 1:2 with " << kMarkerStyle << title_clause(marker_title(panel));
      first = false;
    }
    if (shared_key && p == 0)
      // Entries first seen in a later panel: drawn here as empty series so
      // that the one legend holds them.
      for (std::size_t i = 0; i < legend.titles.size(); ++i)
        if (first_time(legend.titles[i])) {
          gp << (first ? "" : ", ") << "NaN with " << legend.styles[i] << " title "
             << quoted(legend.titles[i]);
          first = false;
        }
    gp << "\n";
    // Back to gnuplot's defaults for the next panel.
    if (panel.equal_axes) gp << "set autoscale x\nset autoscale y\n";
    if (panel.y_from_zero && !panel.log_y) gp << "set autoscale y\n";
    if (!panel.xtic_labels.empty()) gp << "set xtics autofreq\n";
    if (panel.box_width > 0.0) gp << "set boxwidth\n";
  }
  gp << "unset multiplot\nunset output\n";
  return gp.str();
}

}  // namespace

const char* plot_color(int index) {
  static const char* const kOkabeIto[] = {"#0072B2", "#D55E00", "#009E73",
                                          "#CC79A7", "#E69F00", "#56B4E9"};
  const int n = static_cast<int>(std::size(kOkabeIto));
  return kOkabeIto[((index % n) + n) % n];
}

bool gnuplot_available() { return std::system("gnuplot --version >/dev/null 2>&1") == 0; }

void render_figure(const Figure& fig, const std::filesystem::path& stem) {
  // Every file of the figure is replaced whole or not at all: the data, the
  // script and gnuplot's outputs are written under temporary names and
  // renamed into place only once gnuplot has succeeded.
  if (!gnuplot_available())
    throw RunFailure("gnuplot is not on the PATH: cannot draw " + stem.string() +
                     ".svg (install gnuplot-nox; scripts/install-deps.sh installs it); no figure "
                     "file was written");
  const std::filesystem::path data = stem.string() + ".dat";
  io::AtomicFile data_file(data, "figure data");
  {
    std::ostream& out = data_file.stream();
    out << std::setprecision(10);
    for (const PlotPanel& panel : fig.panels) {
      for (const PlotSeries& s : panel.series) {
        put_comment_line(out, panel.title + ": " + s.title);
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
          if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
          out << s.x[i] << " " << s.y[i];
          if (!s.labels.empty()) {
            // A quoted string column; gnuplot data strings cannot escape ".
            std::string text = i < s.labels.size() ? s.labels[i] : std::string();
            std::replace(text.begin(), text.end(), '"', '\'');
            out << " \"" << text << "\"";
          }
          out << "\n";
        }
        out << "\n\n";
      }
      // Vertical markers span the panel's data range in y.
      double lo = INFINITY, hi = -INFINITY;
      for (const PlotSeries& s : panel.series)
        for (double v : s.y)
          if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
      if (!(lo <= hi)) lo = 0, hi = 1;
      for (double x : panel.vertical_markers)
        out << "# marker\n" << x << " " << lo << "\n" << x << " " << hi << "\n\n\n";
    }
    data_file.flush();
  }
  const std::filesystem::path script = stem.string() + ".gp";
  const std::string svg = stem.filename().string() + ".svg",
                    png = stem.filename().string() + ".png";
  io::AtomicFile script_file(script, "gnuplot script");
  script_file.stream() << "# Generated by formtune: gnuplot " << script.filename().string()
                       << " redraws " << stem.filename().string() << ".svg and .png\n"
                       << script_for(fig, data.filename(), "svg dynamic", svg)
                       << script_for(fig, data.filename(), "pngcairo", png);
  script_file.flush();
  // The script gnuplot runs reads the data's temporary and writes temporaries.
  const std::filesystem::path dir = stem.parent_path().empty() ? "." : stem.parent_path();
  const std::string tag = ".tmp-" + std::to_string(::getpid());
  const std::filesystem::path svg_tmp = dir / (svg + tag), png_tmp = dir / (png + tag);
  io::AtomicFile run_file(dir / (stem.filename().string() + ".run.gp"), "gnuplot script");
  run_file.stream() << script_for(fig, data_file.temp_path().filename(), "svg dynamic",
                                  svg_tmp.filename())
                    << script_for(fig, data_file.temp_path().filename(), "pngcairo",
                                  png_tmp.filename());
  run_file.flush();
  const std::filesystem::path log = stem.string() + ".gnuplot.log" + tag;
  const std::string command = "cd " + shell_quoted(dir.string()) + " && gnuplot " +
                              shell_quoted(run_file.temp_path().filename().string()) + " >" +
                              shell_quoted(log.filename().string()) + " 2>&1";
  const int status = std::system(command.c_str());
  std::error_code ec;
  auto nonempty = [&](const std::filesystem::path& p) {
    std::error_code e;
    return std::filesystem::file_size(p, e) > 0 && !e;
  };
  if (status != 0 || !nonempty(svg_tmp) || !nonempty(png_tmp)) {
    std::ifstream in(log);
    std::string first_line;
    std::getline(in, first_line);
    std::filesystem::remove(log, ec);
    std::filesystem::remove(svg_tmp, ec);
    std::filesystem::remove(png_tmp, ec);
    // Ctrl-C reached gnuplot (the terminal signals the whole foreground
    // process group) while system(3) ignored SIGINT here: raised again, so
    // that the program's handler (or the default action) sees it.
    if (status != -1 && ((WIFSIGNALED(status) && WTERMSIG(status) == SIGINT) ||
                         (WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGINT))) {
      std::raise(SIGINT);
      throw ReportInterrupted("gnuplot was interrupted drawing " + script.string() +
                              "; the old figure files are left as they were");
    }
    throw RunFailure("gnuplot failed on " + script.string() +
                     (first_line.empty() ? "" : ": " + io::one_line(first_line, 200)) +
                     " (is gnuplot-nox installed? is the disk full?); the old figure files are "
                     "left as they were");
  }
  std::filesystem::remove(log, ec);
  run_file.discard();
  data_file.commit();
  script_file.commit();
  for (const auto& [from, to] : {std::pair{svg_tmp, dir / svg}, std::pair{png_tmp, dir / png}}) {
    std::filesystem::rename(from, to, ec);
    if (ec) {
      const std::string why = ec.message();
      std::filesystem::remove(from, ec);
      throw RunFailure(to.string() + ": cannot replace the figure (" + why + ")");
    }
  }
}

}  // namespace formtune
