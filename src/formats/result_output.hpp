// Writers for simulation results: the JSON of docs/formats.md §8 and the --trace
// CSV (the human table is reports/simulation_table.hpp). Pure functions on
// streams; the program decides where they go.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include <vector>

#include "formtune/simulation/reproduce.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune {

/// {"d1": …, "d2": …, "beta": …, "xc": …, "yc": …, "theta": …}
nlohmann::json per_variable_json(const Vec6& values);

/// The `simulate --json` object of docs/formats.md §8.
nlohmann::json simulation_json(const SimulationResult& result);

/// What `simulate --json` prints for a run that failed (exit status 1) or
/// was interrupted (status "interrupted", exit status 130):
/// {"controller", "status", "mode", "t" (the time it stopped [s]), "message",
///  "solver": {"steps", "rhs_evaluations", "restarts"}}.
nlohmann::json simulation_failure_json(const SimulationResult& result);

/// {"scenario": label, "results": [simulate --json object + "status" (+ "message")]}:
/// the results.json of `simulate --report` and `simulate --controller all --json`.
nlohmann::json simulate_report_json(const std::string& label,
                                    const std::vector<SimulationResult>& runs);

/// The `reproduce --json` object of docs/formats.md §8.
nlohmann::json study_json(const std::vector<ExperimentRun>& runs);

/// The time series as CSV: t, q (6), q_d (6), every robot state (15), U_c (6), U_ref (6).
void write_trace_csv(std::ostream& out, const SimulationResult& result);

/// Formats a number for tables: 4 significant digits, scientific when large.
std::string format_number(double value, int significant = 4);

}  // namespace formtune
