// Reports of robustness sweeps: a human summary (the table of the summed ISE)
// and the figure of ISE against the perturbation; the CSV and JSON writers are
// formtune/formats/sweep_output.hpp. (Compiled into formtune_reports.)
#pragma once

#include <ostream>
#include <string>

#include "formtune/reports/plot.hpp"
#include "formtune/tuning/gains/sweep.hpp"

namespace formtune {

/// Sum of the six ISE per point (rows) and controller (columns).
void write_sweep_table(std::ostream& out, const std::string& source,
                       const tuning::SweepProblem& problem, const tuning::SweepResult& result);

/// Total ISE (log scale) and each variable's ISE against the parameter, one
/// series per controller; failed points are left out.
Figure sweep_figure(const tuning::SweepProblem& problem, const tuning::SweepResult& result);

}  // namespace formtune
