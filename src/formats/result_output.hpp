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
/// The columns of a trace (write_trace_csv, and Python's arrays) for q's
/// `variables` (the triangle's six or the 2N of N robots): t, q, q_d, the
/// robots' x, y, psi, u, w, then u_c, w_c and u_ref, w_ref per robot.
std::vector<std::string> trace_columns(const std::vector<std::string>& variables);

nlohmann::json per_variable_json(const Eigen::Ref<const Eigen::VectorXd>& values,
                                 const std::vector<std::string>& names);
/// The same with the triangle's names (d1 … theta; values holds 6).
nlohmann::json per_variable_json(const Eigen::Ref<const Eigen::VectorXd>& values);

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
