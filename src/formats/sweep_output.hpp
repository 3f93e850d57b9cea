// Writers for robustness sweeps: the table of per-variable ISE as CSV and
// JSON; the human summary and the figure are formtune/reports/sweep_report.hpp.
// Pure functions on streams. (Compiled into formtune_tuning_formats.)
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>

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

}  // namespace formtune
