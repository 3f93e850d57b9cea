// Writers for simulation results: the JSON of docs/formats.md §8, human tables, and the
// --trace CSV. Pure functions on streams; the program decides where they go.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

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

/// A human-readable summary: ISE/IAE/ITAE table, effort, final state, solver.
void write_simulation_table(std::ostream& out, const std::string& source,
                            const SimulationResult& result);

/// The time series as CSV: t, q (6), q_d (6), every robot state (15), U_c (6), U_ref (6).
void write_trace_csv(std::ostream& out, const SimulationResult& result);

/// Formats a number for tables: 4 significant digits, scientific when large.
std::string format_number(double value, int significant = 4);

}  // namespace formtune
