#include "formtune/tuning/gains/gain_space.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace formtune::tuning {

GainSpace::GainSpace(const std::vector<TunedGain>& tuned) : gains_(tuned) {
  for (const TunedGain& g : gains_) {
    const std::vector<std::string> names = value_names(g);
    for (std::size_t i = 0; i < names.size(); ++i) {
      SearchVariable v;
      v.gain = g.name;
      v.component = g.per_component ? static_cast<int>(i) : -1;
      v.column = names[i];
      v.scale = g.scale;
      const Eigen::Index b = g.lower.size() == 1 ? 0 : static_cast<Eigen::Index>(i);
      v.lower = g.lower(b);
      v.upper = g.upper(b);
      assert(v.lower > 0.0 && v.upper > v.lower);
      variables_.push_back(v);
    }
  }
}

Eigen::VectorXd GainSpace::values_of_unit(const double* unit) const {
  Eigen::VectorXd values(dimension());
  for (int i = 0; i < dimension(); ++i) {
    const SearchVariable& v = variables_[i];
    const double t = std::clamp(unit[i], 0.0, 1.0);
    double g = 0.0;
    if (t == 0.0 || t == 1.0)  // the bounds exactly, not exp(log(bound))
      g = t == 0.0 ? v.lower : v.upper;
    else if (v.scale == Scale::kLog)
      g = std::exp(std::log(v.lower) + t * (std::log(v.upper) - std::log(v.lower)));
    else
      g = v.lower + t * (v.upper - v.lower);
    values(i) = std::clamp(g, v.lower, v.upper);
  }
  return values;
}

Eigen::VectorXd GainSpace::value_derivatives(const Eigen::VectorXd& values) const {
  Eigen::VectorXd d(dimension());
  for (int i = 0; i < dimension(); ++i) {
    const SearchVariable& v = variables_[i];
    d(i) = v.scale == Scale::kLog ? values(i) * (std::log(v.upper) - std::log(v.lower))
                                  : v.upper - v.lower;
  }
  return d;
}

Eigen::VectorXd GainSpace::unit_of_values(const Eigen::VectorXd& values) const {
  Eigen::VectorXd unit(dimension());
  for (int i = 0; i < dimension(); ++i) {
    const SearchVariable& v = variables_[i];
    double t = 0.0;
    if (v.scale == Scale::kLog)
      t = (std::log(values(i)) - std::log(v.lower)) / (std::log(v.upper) - std::log(v.lower));
    else
      t = (values(i) - v.lower) / (v.upper - v.lower);
    unit(i) = std::clamp(t, 0.0, 1.0);
  }
  return unit;
}

Eigen::VectorXd GainSpace::values_of(const Gains& gains) const {
  Eigen::VectorXd values(dimension());
  for (int i = 0; i < dimension(); ++i) {
    const SearchVariable& v = variables_[i];
    const double* data = gain_by_name(gains, v.gain);
    const int size = gain_size(v.gain);
    double g = 0.0;
    if (v.component >= 0) {
      g = data[v.component];
    } else if (v.scale == Scale::kLog) {
      double sum_log = 0.0;
      for (int k = 0; k < size; ++k) sum_log += std::log(data[k]);
      g = std::exp(sum_log / size);
      // exp(log(x)) may be an ulp off x; keep equal components exact.
      if (std::all_of(data, data + size, [&](double d) { return d == data[0]; })) g = data[0];
    } else {
      double sum = 0.0;
      for (int k = 0; k < size; ++k) sum += data[k];
      g = sum / size;
      if (std::all_of(data, data + size, [&](double d) { return d == data[0]; })) g = data[0];
    }
    values(i) = std::clamp(g, v.lower, v.upper);
  }
  return values;
}

void GainSpace::apply(const Eigen::VectorXd& values, Gains& gains) const {
  assert(values.size() == dimension());
  for (int i = 0; i < dimension(); ++i) {
    const SearchVariable& v = variables_[i];
    const GainRef ref = gain_by_name(gains, v.gain);
    if (v.component >= 0)
      ref.data[v.component] = values(i);
    else
      for (int k = 0; k < ref.size; ++k) ref.data[k] = values(i);
  }
}

bool GainSpace::represents(const Gains& gains) const {
  Gains copy = gains;
  apply(values_of(gains), copy);
  bool same = true;
  for_each_gain(copy, [&](const GainInfo& info, const auto& member) {
    const double* original = gain_by_name(gains, info.name);
    for (int k = 0; k < member.size(); ++k) same = same && member(k) == original[k];
  });
  return same;
}

}  // namespace formtune::tuning
