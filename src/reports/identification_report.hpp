// The report of `formtune identify --report DIR`: the parameter table
// with 95% intervals and the unidentifiable parameters flagged, the correlations,
// the fit quality on the fitting and validation logs, and gnuplot figures of the
// measured against the simulated velocities and of the residuals. The
// `identify --json` object (DIR/identification.json, so that the report and
// the command print the same) and the fit tables are
// formtune/formats/identification_json.hpp; the figures are drawn by
// identification_figures.hpp.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "formtune/reports/report_directory.hpp"
#include "formtune/tuning/identification/identification.hpp"

namespace formtune {

struct IdentificationReportOptions {
  /// How the report was made, quoted at its top (e.g. the command line); may be empty.
  std::string command;
  /// The identified-robot file written with it, if any (named in the report).
  std::string robot_file;
  /// Most points drawn per series (> 0): longer logs are drawn every k-th
  /// sample (the statistics and histograms use every sample).
  std::size_t max_plot_points = 5000;
  /// Bins of each residual histogram (> 1).
  int histogram_bins = 41;
};

/// Names of the figures the report draws (stems under DIR/figures/, without
/// extension), in the order of the report: per fitting log "fit-K-NAME"
/// (measured and simulated u, w against time), "fit-residuals", then per
/// validation log "validation-K-NAME" and "validation-residuals" (if any).
/// NAME is the log's file name without directory and extension, with
/// characters other than letters, digits, '-', '_' and '.' replaced by '_'.
std::vector<std::string> identification_figure_stems(
    const identification::IdentificationReport& report);

/// Writes DIR/report.md, DIR/identification.json (identification_json),
/// DIR/fits/STEM.csv (t, u_ref, w_ref, u, w, u_sim, w_sim per log, every
/// sample) and the figures DIR/figures/STEM.{svg,png} with their gnuplot
/// scripts and data, replacing DIR whole or leaving it as it was
/// (report_directory.hpp). Throws InputError when DIR cannot be made,
/// RunFailure when gnuplot fails, ReportInterrupted on Ctrl-C.
void write_identification_report(const identification::IdentificationReport& report,
                                 const IdentificationReportOptions& options, ReportDirectory& dir);

}  // namespace formtune
