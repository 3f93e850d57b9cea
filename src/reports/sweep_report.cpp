#include "formtune/reports/sweep_report.hpp"

#include <iomanip>

#include "formtune/formats/result_output.hpp"
#include "formtune/reports/reproduce_report.hpp"

namespace formtune {

namespace {

constexpr const char* kVariables[6] = {"d1", "d2", "beta", "xc", "yc", "theta"};

const tuning::SweepCell& cell_of(const tuning::SweepProblem& p, const tuning::SweepResult& r,
                                 std::size_t c, std::size_t k) {
  return r.cells[c * p.points.size() + k];
}

}  // namespace

void write_sweep_table(std::ostream& out, const std::string& source, const tuning::SweepProblem& p,
                       const tuning::SweepResult& r) {
  out << source << ": " << p.controllers.size() << " cascade(s) × " << p.points.size()
      << " plant(s) of " << p.scenario_label << ", " << r.cells.size() << " simulations in "
      << format_number(r.seconds, 3) << " s, " << r.failed << " failed\n";
  out << "sum of the six ISE\n" << std::setw(20) << p.parameter_name();
  for (const auto& c : p.controllers) out << std::setw(12) << c.label;
  out << "\n";
  for (std::size_t k = 0; k < p.points.size(); ++k) {
    out << std::setw(20) << format_number(p.points[k].value);
    for (std::size_t c = 0; c < p.controllers.size(); ++c) {
      const tuning::SweepCell& cell = cell_of(p, r, c, k);
      out << std::setw(12)
          << (cell.status == SimulationStatus::kOk
                  ? format_number(cell.metrics.ise.sum())
                  : std::string(status_name(cell.status)).substr(0, 11));
    }
    out << "\n";
  }
}

Figure sweep_figure(const tuning::SweepProblem& p, const tuning::SweepResult& r) {
  Figure f;
  f.title = "ISE over " + p.parameter_name() + " (" + p.scenario_label + ")";
  f.columns = 2;
  const std::string xlabel = p.parameter == tuning::SweepParameter::kDisturbanceFactor
                                 ? "disturbance factor k [-]"
                                 : "sample [-]";
  // Each cascade in its colour of every report, unless two lines share a cascade.
  bool distinct_kinds = true;
  for (std::size_t a = 0; a < p.controllers.size(); ++a)
    for (std::size_t b = 0; b < a; ++b)
      distinct_kinds = distinct_kinds && p.controllers[a].kind != p.controllers[b].kind;
  for (int panel = -1; panel < 6; ++panel) {
    PlotPanel pp;
    pp.title = panel < 0 ? "sum of the six ISE" : std::string("ISE ") + kVariables[panel];
    pp.xlabel = xlabel;
    // Lengths give m² s, angles rad² s; the sum adds both as numbers.
    pp.ylabel = panel < 0                             ? "ISE sum [m² s + rad² s]"
                : (panel == kBeta || panel == kTheta) ? "ISE [rad² s]"
                                                      : "ISE [m² s]";
    pp.log_y = true;
    for (std::size_t c = 0; c < p.controllers.size(); ++c) {
      PlotSeries s;
      s.title = p.controllers[c].label;
      s.style = "linespoints";
      if (distinct_kinds) s.color = cascade_color(cascade_name(p.controllers[c].kind));
      for (std::size_t k = 0; k < p.points.size(); ++k) {
        const tuning::SweepCell& cell = cell_of(p, r, c, k);
        if (cell.status != SimulationStatus::kOk) continue;
        const double y = panel < 0 ? cell.metrics.ise.sum() : cell.metrics.ise(panel);
        if (!(y > 0.0)) continue;
        s.x.push_back(p.points[k].value);
        s.y.push_back(y);
      }
      pp.series.push_back(s);
    }
    f.panels.push_back(pp);
  }
  f.height_px = 1400;
  return f;
}

}  // namespace formtune
