#include "formtune/reports/simulation_table.hpp"

#include <iomanip>

#include "formtune/formats/result_output.hpp"

namespace formtune {

void write_simulation_table(std::ostream& out, const std::string& source,
                            const SimulationResult& r) {
  out << "formtune simulate " << source << ": " << r.controller << ", "
      << (r.sampled ? "sampled" : "continuous") << " mode, " << format_number(r.final_time_s, 6)
      << " s\n\n";
  out << std::left << std::setw(8) << "metric";
  for (const char* name : kFormationNames) out << std::right << std::setw(12) << name;
  out << "\n";
  auto row = [&](const char* name, const Vec6& v) {
    out << std::left << std::setw(8) << name;
    for (int k = 0; k < 6; ++k) out << std::right << std::setw(12) << format_number(v(k));
    out << "\n";
  };
  row("ISE", r.metrics.ise);
  row("IAE", r.metrics.iae);
  row("ITAE", r.metrics.itae);
  out << "\ncontrol effort  ∫|U_ref|² dt = " << format_number(r.metrics.effort, 6) << "\n";
  out << "final q         [";
  for (int k = 0; k < 6; ++k) out << (k ? ", " : "") << format_number(r.final_q(k), 6);
  out << "]\n";
  for (int i = 0; i < 3; ++i) {
    const auto& s = r.final_robots[i];
    out << "robot " << i + 1 << "         x = " << format_number(s(0), 6)
        << "  y = " << format_number(s(1), 6) << "  psi = " << format_number(s(2), 6)
        << "  u = " << format_number(s(3), 6) << "  w = " << format_number(s(4), 6) << "\n";
  }
  out << "solver          " << r.steps << " steps, " << r.rhs_evaluations
      << " right-hand-side evaluations, " << r.restarts << " (re)starts\n";
}

}  // namespace formtune
