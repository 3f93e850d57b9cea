#include "formtune/tuning/gains/tuning_problem.hpp"

#include "formtune/simulation/sensitivity.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace formtune::tuning {

int OptimizerSettings::default_max_evaluations(int n) { return 150 + 75 * n; }

int gain_size(std::string_view name) {
  const GainInfo* info = gain_info(name);
  // Tuning problems are over the triangle's six formation variables
  // (TuningProblem::validate refuses a virtual structure).
  return info ? info->size_for(kTriangle) : 0;
}

std::vector<std::string> value_names(const TunedGain& gain) {
  const int size = gain_size(gain.name);
  if (!gain.per_component) return {gain.name};
  std::vector<std::string> names;
  for (int k = 0; k < size; ++k)
    names.push_back(gain.name + "_" + (size == 6 ? kFormationNames[k] : (k == 0 ? "u" : "w")));
  return names;
}

std::vector<TunedGain> gains_used_by(const TuningProblem& problem, CascadeKind kind) {
  std::vector<TunedGain> used;
  for (const TunedGain& g : problem.tune)
    if (cascade_uses_gain(kind, g.name)) used.push_back(g);
  return used;
}

bool is_gradient_algorithm(const std::string& name) {
  const std::string bare = name.rfind("NLOPT_", 0) == 0 ? name.substr(6) : name;
  return bare.rfind("LD_", 0) == 0;
}

std::string gradient_problem(const TuningProblem& problem) {
  if (problem.objective.aggregate == ScenarioAggregate::kMax)
    return "objective.aggregate: max is not differentiable where the largest scenario cost "
           "changes hands (use sum)";
  if (problem.robust && problem.robust->aggregate == SampleAggregate::kMax)
    return "robust.aggregate: max is not differentiable where the worst plant sample changes "
           "(use mean)";
  for (std::size_t s = 0; s < problem.scenarios.size(); ++s)
    for (CascadeKind kind : problem.cascades) {
      Scenario copy = problem.scenarios[s].scenario;
      copy.controller.kind = kind;
      if (const std::string why = sensitivity_problem(copy); !why.empty())
        return "scenarios[" + std::to_string(s) + "]: " + problem.scenarios[s].label + " with " +
               cascade_name(kind) + ": " + why;
    }
  return {};
}

std::string TuningProblem::validate() const {
  std::ostringstream os;
  if (scenarios.empty()) return "scenarios: expected at least one scenario";
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    if (!(scenarios[s].weight > 0.0))
      return "scenarios[" + std::to_string(s) + "].weight: expected a number > 0";
    if (scenarios[s].scenario.reference.shape)
      return "scenarios[" + std::to_string(s) + "]: " + kShapeNotTunable;
    for (CascadeKind kind : cascades) {
      Scenario copy = scenarios[s].scenario;
      copy.controller.kind = kind;
      if (const std::string p = copy.validate(); !p.empty())
        return "scenarios[" + std::to_string(s) + "]: " + scenarios[s].label + " with " +
               cascade_name(kind) + ": " + p;
    }
  }
  if (cascades.empty()) return "controller: expected at least one cascade";
  for (std::size_t i = 0; i < cascades.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (cascades[i] == cascades[j])
        return "controller: " + cascade_name(cascades[i]) + " is listed twice";
  if (tune.empty()) return "tune: expected at least one gain";
  for (const TunedGain& g : tune) {
    const std::string path = "tune." + g.name;
    const int size = gain_size(g.name);
    if (size == 0) return path + ": not a numeric gain";
    const Eigen::Index n = g.per_component ? size : 1;
    if (g.lower.size() != n && g.lower.size() != 1) return path + ".lower: wrong size";
    if (g.upper.size() != g.lower.size()) return path + ".upper: expected as many values as lower";
    for (Eigen::Index k = 0; k < g.lower.size(); ++k) {
      if (!(g.lower(k) > 0.0)) return path + ".lower: expected a number > 0";
      if (!(g.upper(k) > g.lower(k)) || !std::isfinite(g.upper(k)))
        return path + ".upper: expected a finite number > lower";
    }
    if (std::none_of(cascades.begin(), cascades.end(),
                     [&](CascadeKind k) { return cascade_uses_gain(k, g.name); }))
      return path + ": no listed cascade uses this gain";
  }
  if ((objective.weights.array() < 0.0).any() || !objective.weights.allFinite())
    return "objective.weights: expected numbers >= 0";
  if (!(objective.effort >= 0.0) || !std::isfinite(objective.effort))
    return "objective.effort: expected a number >= 0";
  if (objective.weights.sum() == 0.0 && objective.effort == 0.0)
    return "objective: every weight and the effort are 0, so every gain costs 0";
  if (robust) {
    if (robust->samples < 1)
      return "robust.samples: expected a whole number >= 1, got " + std::to_string(robust->samples);
    if (robust->samples > kMaxPlantSamples)
      return "robust.samples: expected at most " + std::to_string(kMaxPlantSamples) +
             " samples (every evaluation simulates each one), got " +
             std::to_string(robust->samples);
    if (!robust->from && !(robust->phi_spread >= 0.0 && robust->phi_spread < 1.0))
      return "robust.phi_spread: expected a number in [0, 1)";
    if (robust->from && !(robust->from->mean(0) > 0.0 && robust->from->mean(1) > 0.0))
      return "robust.from: expected phi1 > 0 and phi2 > 0";
    if (!(robust->inflate > 0.0) || !std::isfinite(robust->inflate))
      return "robust.inflate: expected a finite number > 0";
    if (!robust->from && robust->inflate != 1.0)
      return "robust.inflate: a factor on the covariance of `from`, so only with from";
  }
  if (optimizer.algorithms.empty()) return "optimizer.algorithm: expected at least one algorithm";
  for (const std::string& a : optimizer.algorithms)
    if (is_gradient_algorithm(a))
      if (const std::string why = gradient_problem(*this); !why.empty())
        return "optimizer.algorithm: " + a +
               " needs the gradient of the cost, which is not defined here: " + why;
  if (optimizer.max_evaluations < 0)
    return "optimizer.max_evaluations: expected a whole number >= 1";
  if (optimizer.threads < 0) return "optimizer.threads: expected a whole number >= 1";
  return {};
}

}  // namespace formtune::tuning
