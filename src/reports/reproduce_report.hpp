// The report of `formtune reproduce`: the paper's Tables 1–2 beside ours,
// figures like the paper's Figures 4–7 and the commanded velocities, and a
// paragraph per experiment drawn from the numbers.
#pragma once

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "formtune/reports/plot.hpp"
#include "formtune/reports/report_directory.hpp"
#include "formtune/simulation/reproduce.hpp"

namespace formtune {

/// The experiments of the study and their table titles.
struct StudyExperiment {
  std::string preset;
  std::string title;
};
const std::vector<StudyExperiment>& paper_experiments();

/// One ISE table like the paper's (rows controllers, columns d1…theta), each
/// cell "ours (paper)", as Markdown or as aligned text.
void write_ise_table(std::ostream& out, const StudyExperiment& experiment,
                     const std::vector<ExperimentRun>& runs, bool markdown);

/// Both tables in Markdown with the note on how our set-up differs: the
/// content of tables.md, which tests compare with reports/paper/tables.md.
std::string ise_tables_markdown(const std::vector<ExperimentRun>& runs);

/// The note under the tables.
std::string setup_note();

/// What the numbers say about one experiment (best cascade, the paper's claims).
std::string experiment_findings(const std::string& preset, const std::vector<ExperimentRun>& runs);

/// One set of curves in a report figure: its legend text, its colour
/// ("#rrggbb"; empty: by the legend text) and a run simulated with a trace.
struct ReportRun {
  std::string name;
  std::string color;
  const SimulationResult* result = nullptr;
};

/// The colour of a cascade in every report (plot_color of its position in
/// kCascadeNames), so pd is the same colour in every figure.
std::string cascade_color(const std::string& controller);

/// The report figures, for a scenario called `label` (in the titles): the six
/// formation errors q~ against time, one panel each; the centroid path
/// against the reference; the six commands U_ref as sent. `markers` are times
/// drawn as dashed lines labelled "disturbance". The runs must have traces;
/// the centroid figure takes the reference from the first.
Figure formation_error_figure(const std::string& label, const std::vector<ReportRun>& runs,
                              const std::vector<double>& markers);
/// The reference's legend entry is `reference_title` (a waypoint path names its file).
Figure centroid_path_figure(const std::string& label, const std::vector<ReportRun>& runs,
                            const std::string& reference_title = "reference");
Figure command_figure(const std::string& label, const std::vector<ReportRun>& runs,
                      const std::vector<double>& markers);
/// The robots' paths and the formation at a few instants, one panel per run
/// (small multiples): every robot's point of interest over the run, the
/// reference's centroid path, and at 4 instants (the start, a third, two
/// thirds, the end) the robots as filled dots beside their desired points
/// (the inverse of q_d: docs/model.md §2.2, §2.7) as open circles. Works for
/// both cluster spaces (q's size says which).
Figure formation_figure(const std::string& label, const std::vector<ReportRun>& runs);

/// Writes DIR/report.md, tables.md, results.json, the figures (SVG and PNG,
/// with their gnuplot scripts and data) and traces/*.csv, replacing DIR whole
/// or leaving it as it was (report_directory.hpp). The runs must have been
/// simulated with a trace.
void write_reproduce_report(const std::vector<ExperimentRun>& runs, ReportDirectory& dir);

}  // namespace formtune
