// The search space of one cascade: the tuned values of the gains it uses,
// each normalized to [0, 1] so that every NLopt algorithm sees a unit box.
//
//   log scale:    t = (ln g - ln lower) / (ln upper - ln lower)
//   linear scale: t = (g - lower) / (upper - lower)
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "formtune/tuning/gains/tuning_problem.hpp"

namespace formtune::tuning {

/// One scalar the optimizer moves.
struct SearchVariable {
  std::string gain;    ///< e.g. "kV"
  int component = -1;  ///< -1: every component of the gain (shared)
  std::string column;  ///< "kV" (shared) or "kV_u"
  Scale scale = Scale::kLog;
  double lower = 0.0;
  double upper = 0.0;
};

class GainSpace {
 public:
  /// `tuned`: the gains the cascade uses (gains_used_by), bounds resolved.
  explicit GainSpace(const std::vector<TunedGain>& tuned);

  int dimension() const { return static_cast<int>(variables_.size()); }
  const std::vector<SearchVariable>& variables() const { return variables_; }
  /// The tuned gains, in order (for the YAML block and the JSON).
  const std::vector<TunedGain>& gains() const { return gains_; }

  /// Physical values (clamped into the bounds) of a unit point (clamped into [0, 1]).
  Eigen::VectorXd values_of_unit(const double* unit) const;
  /// d value_i / d t_i at the physical values (the chain rule from the
  /// gradient in natural units to the unit box): value_i (ln upper - ln lower)
  /// on a log scale, upper - lower on a linear one.
  Eigen::VectorXd value_derivatives(const Eigen::VectorXd& values) const;
  /// The unit point of physical values.
  Eigen::VectorXd unit_of_values(const Eigen::VectorXd& values) const;

  /// The values that represent `gains`: a shared gain takes the geometric
  /// (log) or arithmetic (linear) mean of its components; then clamped.
  Eigen::VectorXd values_of(const Gains& gains) const;
  /// Writes the values into `gains` (a shared value into every component).
  void apply(const Eigen::VectorXd& values, Gains& gains) const;
  /// Whether apply(values_of(gains)) reproduces `gains` exactly.
  bool represents(const Gains& gains) const;

 private:
  std::vector<TunedGain> gains_;
  std::vector<SearchVariable> variables_;
};

}  // namespace formtune::tuning
