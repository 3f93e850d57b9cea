#include "formtune/reports/simulation_table.hpp"

#include <iomanip>

#include "formtune/formats/result_output.hpp"

namespace formtune {

void write_simulation_table(std::ostream& out, const std::string& source,
                            const SimulationResult& r) {
  out << "formtune simulate " << source << ": " << r.controller << ", "
      << (r.sampled ? "sampled" : "continuous") << " mode, " << format_number(r.final_time_s, 6)
      << " s\n\n";
  const std::size_t n = r.variables.size();
  if (n <= 6) {
    // A row per metric, a column per variable (the triangle's table).
    out << std::left << std::setw(8) << "metric";
    for (const std::string& name : r.variables) out << std::right << std::setw(12) << name;
    out << "\n";
    auto row = [&](const char* name, const Eigen::VectorXd& v) {
      out << std::left << std::setw(8) << name;
      for (Eigen::Index k = 0; k < v.size(); ++k)
        out << std::right << std::setw(12) << format_number(v(k));
      out << "\n";
    };
    row("ISE", r.metrics.ise);
    row("IAE", r.metrics.iae);
    row("ITAE", r.metrics.itae);
  } else {
    // 2N variables: a row per variable, so the table stays as wide for any N.
    out << std::left << std::setw(10) << "variable" << std::right << std::setw(12) << "ISE"
        << std::setw(12) << "IAE" << std::setw(12) << "ITAE"
        << "\n";
    for (std::size_t k = 0; k < n; ++k) {
      const auto j = static_cast<Eigen::Index>(k);
      out << std::left << std::setw(10) << r.variables[k] << std::right << std::setw(12)
          << format_number(r.metrics.ise(j)) << std::setw(12) << format_number(r.metrics.iae(j))
          << std::setw(12) << format_number(r.metrics.itae(j)) << "\n";
    }
  }
  out << "\ncontrol effort  ∫|U_ref|² dt = " << format_number(r.metrics.effort, 6) << "\n";
  out << "final q         [";
  for (Eigen::Index k = 0; k < r.final_q.size(); ++k)
    out << (k ? ", " : "") << format_number(r.final_q(k), 6);
  out << "]\n";
  // Every robot up to a dozen; beyond, the first ten (--json has them all).
  const std::size_t robots = r.final_robots.size();
  const std::size_t shown = robots <= 12 ? robots : 10;
  for (std::size_t i = 0; i < shown; ++i) {
    const auto& s = r.final_robots[i];
    std::string label = "robot " + std::to_string(i + 1);
    label.resize(std::max<std::size_t>(label.size() + 1, 16), ' ');
    out << label << "x = " << format_number(s(0), 6) << "  y = " << format_number(s(1), 6)
        << "  psi = " << format_number(s(2), 6) << "  u = " << format_number(s(3), 6)
        << "  w = " << format_number(s(4), 6) << "\n";
  }
  if (shown < robots)
    out << "…               and " << robots - shown << " more robots (--json lists every one)\n";
  out << "solver          " << r.steps << " steps, " << r.rhs_evaluations
      << " right-hand-side evaluations, " << r.restarts << " (re)starts\n";
}

}  // namespace formtune
