// The human-readable summary of one simulation (what `formtune simulate` prints
// without --json). A pure function on a stream; the program decides where it goes.
#pragma once

#include <ostream>
#include <string>

#include "formtune/simulation/simulator.hpp"

namespace formtune {

/// ISE/IAE/ITAE table, effort, final state, solver.
void write_simulation_table(std::ostream& out, const std::string& source,
                            const SimulationResult& result);

}  // namespace formtune
