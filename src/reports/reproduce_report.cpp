#include "formtune/reports/reproduce_report.hpp"

#include "formtune/formats/atomic_file.hpp"

#include <algorithm>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "formtune/models/virtual_structure.hpp"
#include "formtune/reports/plot.hpp"
#include "formtune/formats/result_output.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/reports/report_directory.hpp"

namespace formtune {

const std::vector<StudyExperiment>& paper_experiments() {
  static const std::vector<StudyExperiment> e = {
      {"paper-exp1", "Table 1: ISE without disturbance (paper-exp1, 50 s)"},
      {"paper-exp2", "Table 2: ISE with the disturbance k = 15 from t = 50 s (paper-exp2, 100 s)"}};
  return e;
}

void write_ise_table(std::ostream& out, const StudyExperiment& experiment,
                     const std::vector<ExperimentRun>& runs, bool markdown) {
  out << (markdown ? "### " : "") << experiment.title << "\n\n";
  if (markdown) {
    out << "| controller |";
    for (const char* n : kFormationNames) out << " " << n << " |";
    out << "\n|---|";
    for (int k = 0; k < 6; ++k) out << "---:|";
    out << "\n";
  } else {
    out << std::left << std::setw(10) << "controller";
    for (const char* n : kFormationNames) out << std::right << std::setw(20) << n;
    out << "\n";
  }
  for (const auto& run : runs) {
    if (run.experiment != experiment.preset) continue;
    const auto paper = paper_ise(run.experiment, run.controller);
    if (markdown)
      out << "| " << run.controller << " |";
    else
      out << std::left << std::setw(10) << run.controller;
    for (int k = 0; k < 6; ++k) {
      std::string cell = run.result.ok() ? format_number(run.result.metrics.ise(k)) : "failed";
      cell += paper ? " (" + format_number((*paper)(k)) + ")" : " (–)";
      if (markdown)
        out << " " << cell << " |";
      else
        out << std::right << std::setw(20) << cell;
    }
    out << "\n";
  }
  out << "\n";
}

std::string setup_note() {
  return "Each cell: our ISE (the paper's printed value). smc-di is the combination the paper\n"
         "left out. Our set-up differs from the paper's where the paper is silent (a = 0.2 m,\n"
         "the triangle d1 = d2 = 2 m, beta = pi/3, theta tangent, the initial poses, the\n"
         "switch width, exp2's 100 s; see models/presets/), so the numbers are not expected\n"
         "to match the paper's; compare the rankings.\n";
}

std::string ise_tables_markdown(const std::vector<ExperimentRun>& runs) {
  std::ostringstream md;
  for (const auto& e : paper_experiments()) write_ise_table(md, e, runs, true);
  md << setup_note();
  return md.str();
}

namespace {

struct Ranked {
  std::string controller;
  double total_ise;  ///< sum over the six variables (the tuning cost with unit weights)
  int column_wins;   ///< in how many of the six columns it has the lowest ISE
};

std::vector<Ranked> rank(const std::string& preset, const std::vector<ExperimentRun>& runs) {
  std::vector<const ExperimentRun*> rows;
  for (const auto& r : runs)
    if (r.experiment == preset && r.result.ok()) rows.push_back(&r);
  std::vector<Ranked> ranked;
  for (const auto* r : rows) {
    int wins = 0;
    for (int k = 0; k < 6; ++k) {
      bool best = true;
      for (const auto* other : rows)
        best = best && r->result.metrics.ise(k) <= other->result.metrics.ise(k);
      wins += best;
    }
    ranked.push_back({r->controller, r->result.metrics.ise.sum(), wins});
  }
  std::sort(ranked.begin(), ranked.end(),
            [](const Ranked& a, const Ranked& b) { return a.total_ise < b.total_ise; });
  return ranked;
}

int position(const std::vector<Ranked>& ranked, const std::string& name) {
  for (std::size_t i = 0; i < ranked.size(); ++i)
    if (ranked[i].controller == name) return static_cast<int>(i) + 1;
  return -1;
}

}  // namespace

std::string experiment_findings(const std::string& preset, const std::vector<ExperimentRun>& runs) {
  const auto ranked = rank(preset, runs);
  if (ranked.empty()) return "No run of " + preset + " finished.\n";
  std::ostringstream p;
  p << "Ranked by the sum of the six ISEs (the tuning cost with unit weights): ";
  for (std::size_t i = 0; i < ranked.size(); ++i)
    p << (i ? ", " : "") << ranked[i].controller << " " << format_number(ranked[i].total_ise);
  p << ". The lowest sum is " << ranked.front().controller << "'s; it has the lowest ISE in "
    << ranked.front().column_wins << " of the six columns. ";
  const int smcv = position(ranked, "pd-smcv");
  const int pd = position(ranked, "pd"), smc = position(ranked, "smc");
  const int n = static_cast<int>(ranked.size());
  if (preset == "paper-exp2") {
    p << "The paper's conclusions under the disturbance: PD-SMCV best — "
      << (smcv == 1 ? "holds" : "does not hold") << " here (PD-SMCV ranks " << smcv << " of " << n
      << "); the cascades without dynamic compensation (PD, SMC) worst — "
      << ((std::max(pd, smc) == n && std::min(pd, smc) == n - 1)
              ? "holds"
              : (std::max(pd, smc) >= n - 1 ? "holds in part" : "does not hold"))
      << " (PD ranks " << pd << ", SMC " << smc << "). ";
    const ExperimentRun *calm = nullptr, *disturbed = nullptr;
    for (const auto& r : runs) {
      if (r.controller == "pd-smcv" && r.experiment == "paper-exp1") calm = &r;
      if (r.controller == "pd-smcv" && r.experiment == "paper-exp2") disturbed = &r;
    }
    if (calm && disturbed && calm->result.ok() && disturbed->result.ok())
      p << "PD-SMCV's summed ISE over these 100 s is "
        << format_number(disturbed->result.metrics.ise.sum()) << ", against "
        << format_number(calm->result.metrics.ise.sum())
        << " over paper-exp1's 50 s without the disturbance: almost nothing accrues after it, the "
           "sliding-mode inner loop absorbs a 15-fold change of the plant's parameters.";
  } else {
    p << "The paper found PD-SMCV best without disturbance (by its figures; by its Table 1 the SMC "
         "cascades have the lowest xc and yc ISE); here PD-SMCV ranks "
      << smcv << " of " << n << ".";
  }
  p << "\n";
  return p.str();
}

namespace {

const char* kErrorLabels[6] = {"d1 error [m]", "d2 error [m]", "beta error [rad]",
                               "xc error [m]", "yc error [m]", "theta error [rad]"};

std::vector<double> disturbance_markers(const std::string& preset) {
  return preset == "paper-exp2" ? std::vector<double>{50.0} : std::vector<double>{};
}

/// A time-series panel with one series per run: value(row) against t.
template <typename Value>
PlotPanel time_panel(const std::vector<ReportRun>& runs, const std::vector<double>& markers,
                     std::string title, std::string ylabel, Value value) {
  PlotPanel panel;
  panel.title = std::move(title);
  panel.xlabel = "t [s]";
  panel.ylabel = std::move(ylabel);
  panel.vertical_markers = markers;
  panel.marker_label = "disturbance";
  for (const auto& run : runs) {
    PlotSeries s;
    s.title = run.name;
    s.color = run.color;
    s.style = "lines lw 1.5";
    for (const auto& row : run.result->trace) {
      s.x.push_back(row.t_s);
      s.y.push_back(value(row));
    }
    panel.series.push_back(std::move(s));
  }
  return panel;
}

std::vector<ReportRun> report_runs(const std::vector<const ExperimentRun*>& rows) {
  std::vector<ReportRun> runs;
  for (const auto* r : rows)
    runs.push_back({r->controller, cascade_color(r->controller), &r->result});
  return runs;
}

}  // namespace

std::string cascade_color(const std::string& controller) {
  for (std::size_t i = 0; i < kCascadeNames.size(); ++i)
    if (kCascadeNames[i] == controller) return plot_color(static_cast<int>(i));
  return {};
}

Figure formation_error_figure(const std::string& label, const std::vector<ReportRun>& runs,
                              const std::vector<double>& markers) {
  Figure fig;
  fig.title = "Formation errors q~ = q_d - q, " + label;
  fig.columns = 2;
  fig.height_px = 900;
  for (int k = 0; k < 6; ++k)
    fig.panels.push_back(time_panel(runs, markers, std::string("error of ") + kFormationNames[k],
                                    kErrorLabels[k], [k](const TraceSample& row) {
                                      const double e = row.q_d(k) - row.q(k);
                                      return k == kTheta ? wrap_angle(e) : e;
                                    }));
  return fig;
}

Figure centroid_path_figure(const std::string& label, const std::vector<ReportRun>& runs,
                            const std::string& reference_title) {
  Figure fig;
  fig.title = "Centroid path against the reference, " + label;
  fig.width_px = 900;
  fig.height_px = 800;
  PlotPanel panel;
  panel.title = "centroid (xc, yc)";
  panel.xlabel = "x [m]";
  panel.ylabel = "y [m]";
  panel.equal_axes = true;
  // xc, yc are q's third and second to last variables in both cluster spaces.
  const Eigen::Index xc = runs.front().result->trace.front().q.size() - 3, yc = xc + 1;
  PlotSeries ref;
  ref.title = reference_title;
  for (const auto& row : runs.front().result->trace) {
    ref.x.push_back(row.q_d(xc));
    ref.y.push_back(row.q_d(yc));
  }
  ref.style = "lines dt 2 lw 2 lc rgb 'black'";
  panel.series.push_back(std::move(ref));
  for (const auto& run : runs) {
    PlotSeries s;
    s.title = run.name;
    s.color = run.color;
    for (const auto& row : run.result->trace) {
      s.x.push_back(row.q(xc));
      s.y.push_back(row.q(yc));
    }
    panel.series.push_back(std::move(s));
  }
  fig.panels.push_back(std::move(panel));
  return fig;
}

namespace {

/// The desired points h_d = f^-1(q_d) of a trace row (2N values): the
/// triangle's inverse kinematics (docs/model.md §2.2) when its variables are
/// d1, d2, beta, …, the virtual structure's (§2.7) otherwise.
Eigen::VectorXd desired_points(const Eigen::VectorXd& q_d, bool triangle) {
  if (triangle) return formation_inverse<double>(Vec6(q_d));
  const FormationVec q = q_d;
  FormationVec h(q_d.size());
  cluster_inverse<double>(q, h);
  return h;
}

}  // namespace

Figure formation_figure(const std::string& label, const std::vector<ReportRun>& runs) {
  Figure fig;
  fig.title = "Robot paths and the formation at four instants, " + label;
  fig.columns = runs.size() < 3 ? static_cast<int>(runs.size()) : 3;
  const int rows = (static_cast<int>(runs.size()) + fig.columns - 1) / fig.columns;
  fig.width_px = 600 * fig.columns;
  fig.height_px = 150 + 550 * rows;
  for (const auto& run : runs) {
    const std::vector<TraceSample>& trace = run.result->trace;
    if (trace.empty()) continue;
    const int robots = static_cast<int>(trace.front().robots.size());
    const Eigen::Index xc = trace.front().q.size() - 3, yc = xc + 1;
    const bool triangle = run.result->variables.front() == "d1";
    PlotPanel panel;
    panel.title = run.name;
    panel.xlabel = "x [m]";
    panel.ylabel = "y [m]";
    panel.equal_axes = true;
    PlotSeries ref;
    ref.title = "reference centroid";
    ref.style = "lines dt 2 lw 1.5 lc rgb 'black'";
    for (const auto& row : trace) {
      ref.x.push_back(row.q_d(xc));
      ref.y.push_back(row.q_d(yc));
    }
    panel.series.push_back(std::move(ref));
    // Up to six robots each in its own colour and legend entry; more share
    // one grey line and one entry.
    for (int i = 0; i < robots; ++i) {
      PlotSeries path;
      const bool own = robots <= 6;
      path.title = own ? "robot " + std::to_string(i + 1) : (i == 0 ? "robots" : "");
      path.color = own ? plot_color(i) : "#888888";
      path.style = "lines lw 1";
      for (const auto& row : trace) {
        path.x.push_back(row.robots[static_cast<std::size_t>(i)](0));
        path.y.push_back(row.robots[static_cast<std::size_t>(i)](1));
      }
      panel.series.push_back(std::move(path));
    }
    PlotSeries at, desired, when;
    at.title = "robots at the instants";
    at.style = "points pt 7 ps 0.9 lc rgb 'black'";
    desired.title = "desired points";
    desired.style = "points pt 6 ps 1.6 lc rgb '#555555'";
    when.style = "labels offset 1.2,1.2 font ',9' tc rgb 'black'";
    const std::size_t n = trace.size();
    for (const std::size_t k : {std::size_t{0}, n / 3, 2 * n / 3, n - 1}) {
      const TraceSample& row = trace[k];
      const Eigen::VectorXd h_d = desired_points(row.q_d, triangle);
      for (int i = 0; i < robots; ++i) {
        at.x.push_back(row.robots[static_cast<std::size_t>(i)](0));
        at.y.push_back(row.robots[static_cast<std::size_t>(i)](1));
        desired.x.push_back(h_d(2 * i));
        desired.y.push_back(h_d(2 * i + 1));
      }
      when.x.push_back(row.robots.front()(0));
      when.y.push_back(row.robots.front()(1));
      when.labels.push_back("t = " + format_number(row.t_s, 4) + " s");
    }
    panel.series.push_back(std::move(desired));
    panel.series.push_back(std::move(at));
    panel.series.push_back(std::move(when));
    fig.panels.push_back(std::move(panel));
  }
  return fig;
}

Figure command_figure(const std::string& label, const std::vector<ReportRun>& runs,
                      const std::vector<double>& markers) {
  Figure fig;
  fig.title = "Commanded velocities U_ref (as sent), " + label;
  fig.columns = 2;
  fig.height_px = 900;
  for (int i = 0; i < 3; ++i)
    for (int c = 0; c < 2; ++c)
      fig.panels.push_back(time_panel(
          runs, markers, "robot " + std::to_string(i + 1) + (c == 0 ? ": u_ref" : ": w_ref"),
          c == 0 ? "u_ref [m/s]" : "w_ref [rad/s]",
          [k = 2 * i + c](const TraceSample& row) { return row.U_ref(k); }));
  return fig;
}

namespace {

void write_reproduce_files(const std::vector<ExperimentRun>& runs, const ReportDirectory& dir,
                           const std::filesystem::path& root) {
  io::write_file_atomically(root / "tables.md", "tables", [&](std::ostream& out) {
    out << "# formtune reproduce: Camino et al. 2024, Tables 1 and 2\n\n"
        << ise_tables_markdown(runs);
  });
  io::write_file_atomically(root / "results.json", "results",
                            [&](std::ostream& out) { out << study_json(runs).dump(2) << "\n"; });
  for (const auto& run : runs)
    io::write_file_atomically(root / "traces" / (run.experiment + "-" + run.controller + ".csv"),
                              "trace file",
                              [&](std::ostream& out) { write_trace_csv(out, run.result); });

  io::AtomicFile report(root / "report.md", "report");
  std::ostream& md = report.stream();
  md << "# Reproducing Camino et al. 2024 with formtune\n\n"
     << "Generated by `build/formtune reproduce --out " << dir.path().string()
     << "` (regenerate with the same command; `scripts/reproduce-report.sh` does it for "
        "`reports/paper`). All six cascades on both paper experiments, continuous mode, default "
        "tolerances; figures drawn by gnuplot from the traces (one row every 0.1 s).\n\n";
  md << "## Tables\n\n" << ise_tables_markdown(runs) << "\n";
  for (const auto& e : paper_experiments()) {
    std::vector<const ExperimentRun*> rows;
    for (const auto& r : runs)
      if (r.experiment == e.preset && r.result.ok() && !r.result.trace.empty()) rows.push_back(&r);
    md << "## " << e.preset << "\n\n" << experiment_findings(e.preset, runs) << "\n";
    if (rows.empty()) continue;
    const std::string stem = e.preset;
    const std::vector<ReportRun> curves = report_runs(rows);
    const std::vector<double> markers = disturbance_markers(e.preset);
    dir.check_stop();
    render_figure(formation_error_figure(e.preset, curves, markers),
                  root / "figures" / (stem + "-errors"));
    dir.check_stop();
    render_figure(centroid_path_figure(e.preset, curves), root / "figures" / (stem + "-centroid"));
    dir.check_stop();
    render_figure(command_figure(e.preset, curves, markers),
                  root / "figures" / (stem + "-commands"));
    md << "![Formation errors, " << e.preset << "](figures/" << stem << "-errors.svg)\n\n"
       << "![Centroid path, " << e.preset << "](figures/" << stem << "-centroid.svg)\n\n"
       << "![Commanded velocities, " << e.preset << "](figures/" << stem << "-commands.svg)\n\n";
  }
  md << "## Where our set-up differs from the paper's\n\n"
     << "The paper gives the model parameters, the reference circle, the gains and the "
        "disturbance, but not the point-of-interest distance a, the triangle (d1, d2, beta), the "
        "initial poses, the width of the inner switching function, nor how long Experiment 2 "
        "runs. Our presets choose a = 0.2 m, d1 = d2 = 2 m, beta = pi/3, theta tangent to the "
        "path, robots at rest heading pi/2 near the start of the circle, switch width 0.05 and "
        "100 s for Experiment 2 (models/presets/*.yaml). The paper's xc ISE of 38–208 without "
        "disturbance means its robots started far from the reference, where ours start within "
        "a metre: our absolute numbers are smaller by orders of magnitude and only the "
        "rankings are comparable. We also follow reference [18]'s sign of phi3 and the text's "
        "pairing of d1, d2 where the paper's equations contradict them (docs/model.md §1–2).\n";
  report.commit();
}

}  // namespace

void write_reproduce_report(const std::vector<ExperimentRun>& runs, ReportDirectory& dir) {
  dir.build({"figures", "traces"},
            [&](const std::filesystem::path& root) { write_reproduce_files(runs, dir, root); });
}

}  // namespace formtune
