// The cost and its exact gradient at the scenarios' own gains (evaluation 0
// of a tuning run), per cascade of a tuning problem, optionally checked
// against central finite differences: what `formtune gradient` prints
// (docs/tuning.md, "The gradient").
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <string>
#include <vector>

#include "formtune/tuning/gains/cost.hpp"
#include "formtune/tuning/gains/tuning_problem.hpp"

namespace formtune::tuning {

struct GradientCheckOptions {
  /// Also central finite differences of the cost (GradientReport::check).
  bool check = false;
  /// The differences' step: this times |value| (the tuned value at
  /// evaluation 0; 1 if it is 0), in the value's natural units.
  double relative_step = 1e-4;
  /// The differences' simulations run at rtol and atol times this (10^4x
  /// tighter).
  double tolerance_factor = 1e-4;
  const std::atomic<bool>* stop = nullptr;
};

/// One cascade's cost and gradient.
struct GradientReport {
  std::string controller;
  std::vector<std::string> names;  ///< the tuned values as in the history header ("k1", "kV_u")
  Evaluation evaluation;           ///< the cost at evaluation 0 (as `tune` computes it)
  GradientEvaluation gradient;     ///< dC/dv there, natural units, in `names` order
  bool checked = false;
  /// Central differences (C(v + h) - C(v - h)) / 2h at tightened tolerances;
  /// NaN where a simulation failed.
  Eigen::VectorXd difference_gradient;
  /// |gradient - difference| / max(|gradient|, |difference|), 0 when both are 0.
  Eigen::VectorXd relative_difference;
  bool ok() const { return evaluation.ok() && gradient.ok(); }
};

/// The report of one cascade. Throws InputError if gradient_problem(problem)
/// is not empty (the cost has no gradient: the reason names the key).
GradientReport gradient_report(const TuningProblem& problem, CascadeKind kind,
                               const GradientCheckOptions& options = {});

}  // namespace formtune::tuning
