// The paper's study (Camino et al. 2024, Tables 1 and 2): all six cascades on
// both experiments, and the values the paper printed.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "formtune/simulation/simulator.hpp"

namespace formtune {

/// The ISE rows the paper printed ([d1 d2 beta xc yc theta]); smc-di has none.
/// Table 2's PD xc is printed as "1.80E+03" (three digits only).
std::optional<Vec6> paper_ise(const std::string& experiment, const std::string& controller);

struct ExperimentRun {
  std::string experiment;  ///< preset name
  std::string controller;  ///< cascade name
  SimulationResult result;
};

/// Runs every cascade of kCascadeNames on every scenario in `experiments`
/// (already loaded, their controller replaced in turn), on `threads` threads.
/// The order of the returned runs is experiments × kCascadeNames, whatever the
/// thread count.
std::vector<ExperimentRun> run_study(
    const std::vector<std::pair<std::string, Scenario>>& experiments,
    const SimulateOptions& options, int threads);

}  // namespace formtune
