// The report of `formtune simulate SCENARIO --report DIR`: one scenario, one
// or several cascades, in the form of the reproduce report (its figure
// builders, reproduce_report.hpp) — the ISE table, the formation errors
// against time with the disturbance marked, the centroid path against the
// reference, the commands as sent.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "formtune/reports/report_directory.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune {

/// The ISE table of the runs in Markdown: one row per cascade (status, the
/// six ISE with their units, their sum, the effort), then the ranking by the
/// sum when there are several.
std::string simulate_report_table(const std::vector<SimulationResult>& runs);

/// Writes DIR/report.md (what was run, the table, the figures), results.json,
/// figures/{errors,centroid,commands}.{dat,gp,svg,png} and
/// traces/<cascade>.csv, replacing DIR whole or leaving it as it was
/// (report_directory.hpp). `label` names the scenario (a preset name or the
/// file as given), `command` is the command line that made the report. The
/// runs must have been simulated with a trace; a failed run is in the table
/// and drawn up to where it stopped. Throws InputError if DIR cannot be
/// written, RunFailure if gnuplot fails, ReportInterrupted on Ctrl-C.
void write_simulate_report(const std::string& label, const Scenario& scenario,
                           const std::vector<SimulationResult>& runs, ReportDirectory& dir,
                           const std::string& command, double trace_interval_s = 0.1);

}  // namespace formtune
