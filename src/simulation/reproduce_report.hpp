// The report of `formtune reproduce`: the paper's Tables 1–2 beside ours,
// figures like the paper's Figures 4–7 and the commanded velocities, and a
// paragraph per experiment drawn from the numbers.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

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

/// The `reproduce --json` object of docs/formats.md §8.
nlohmann::json study_json(const std::vector<ExperimentRun>& runs);

/// Writes DIR/report.md, tables.md, results.json, the figures (SVG and PNG,
/// with their gnuplot scripts and data) and traces/*.csv. The runs must have
/// been simulated with a trace.
void write_reproduce_report(const std::vector<ExperimentRun>& runs, const std::filesystem::path& dir);

}  // namespace formtune
