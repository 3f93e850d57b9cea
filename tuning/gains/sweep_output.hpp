// Writers for robustness sweeps: the table of per-variable ISE as
// CSV and JSON, a human summary, and the figure of ISE against the
// perturbation. Pure functions on streams. (Compiled into formtune_tuning.)
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>

#include "formtune/plot/plot.hpp"
#include "formtune/tuning/gains/sweep.hpp"

namespace formtune {

/// Header: controller,<parameter>,status,d1,d2,beta,xc,yc,theta,ise_sum,effort,
/// phi1..phi6,message — one row per (controller, point), controller-major;
/// numbers round-trip exactly; the ISE columns are empty for a failed run.
void write_sweep_csv(std::ostream& out, const tuning::SweepProblem& problem,
                     const tuning::SweepResult& result);

/// {"scenario", "parameter", "values": [...], "controllers": [{"controller",
///  "rows": [{"value", "status", "ise": {d1…theta} or null, "ise_sum", "effort",
///  "message"}]}], "failed", "seconds"}
nlohmann::json sweep_json(const tuning::SweepProblem& problem, const tuning::SweepResult& result);

/// Sum of the six ISE per point (rows) and controller (columns).
void write_sweep_table(std::ostream& out, const std::string& source,
                       const tuning::SweepProblem& problem, const tuning::SweepResult& result);

/// Total ISE (log scale) and each variable's ISE against the parameter, one
/// series per controller; failed points are left out.
Figure sweep_figure(const tuning::SweepProblem& problem, const tuning::SweepResult& result);

}  // namespace formtune
