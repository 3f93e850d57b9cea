#include "formtune/tuning/gains/gradient.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "formtune/models/errors.hpp"
#include "formtune/tuning/gains/gain_space.hpp"

namespace formtune::tuning {

namespace {

/// Gains with tuned value i moved by dv: its component, or every component
/// of a shared value (the direction the gradient differentiates along).
Gains moved(Gains g, const SearchVariable& v, double dv) {
  const GainRef ref = gain_by_name(g, v.gain);
  for (int k = 0; k < ref.size; ++k)
    if (v.component < 0 || v.component == k) ref.data[k] += dv;
  return g;
}

}  // namespace

GradientReport gradient_report(const TuningProblem& problem, CascadeKind kind,
                               const GradientCheckOptions& options) {
  if (const std::string why = gradient_problem(problem); !why.empty())
    throw InputError("the cost has no gradient: " + why);
  GradientReport report;
  report.controller = cascade_name(kind);
  const GainSpace space(gains_used_by(problem, kind));
  for (const SearchVariable& v : space.variables()) report.names.push_back(v.column);
  const CostFunction cost(problem, kind);
  const std::vector<Gains> own = cost.scenario_gains();
  report.evaluation = cost.evaluate_gains(own, options.stop);
  if (!report.evaluation.ok()) return report;
  report.gradient = cost.gradient_at(space, own, options.stop);
  if (!report.gradient.ok() || !options.check) return report;

  // Central differences of the cost at tightened tolerances, each scenario
  // keeping its own gains but for the moved value.
  TuningProblem tight = problem;
  for (WeightedScenario& ws : tight.scenarios) {
    ws.scenario.simulation.rtol *= options.tolerance_factor;
    ws.scenario.simulation.atol *= options.tolerance_factor;
  }
  const CostFunction tight_cost(tight, kind);
  const int n = space.dimension();
  const Eigen::VectorXd values =
      space.values_of(problem.scenarios.front().scenario.controller.gains);
  report.checked = true;
  report.difference_gradient =
      Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  report.relative_difference =
      Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  for (int i = 0; i < n; ++i) {
    const SearchVariable& v = space.variables()[static_cast<std::size_t>(i)];
    const double h = options.relative_step * (values(i) != 0.0 ? std::abs(values(i)) : 1.0);
    std::vector<Gains> plus, minus;
    for (const Gains& g : own) {
      plus.push_back(moved(g, v, h));
      minus.push_back(moved(g, v, -h));
    }
    const Evaluation ep = tight_cost.evaluate_gains(plus, options.stop);
    const Evaluation em = tight_cost.evaluate_gains(minus, options.stop);
    if (!ep.ok() || !em.ok()) continue;
    const double fd = (ep.cost - em.cost) / (2.0 * h);
    const double g = report.gradient.gradient(i);
    report.difference_gradient(i) = fd;
    const double scale = std::max(std::abs(g), std::abs(fd));
    report.relative_difference(i) = scale > 0.0 ? std::abs(g - fd) / scale : 0.0;
  }
  return report;
}

}  // namespace formtune::tuning
