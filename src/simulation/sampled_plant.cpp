#include "formtune/simulation/sampled_plant.hpp"

#include <cmath>

#include "formtune/models/errors.hpp"
#include "formtune/simulation/detail/plant_between_samples.hpp"

namespace formtune {

// The plant is detail::PlantBetweenSamples on double, the same template the
// gradient's sampled pass runs on Jets (sensitivity.cpp); this class adds
// the checks of a public API.
struct SampledPlant::Impl {
  Impl(const Scenario& s, const SampledPlantOptions& o)
      : scenario(s), options(o), plant(scenario, o.stop, o.max_steps) {}

  Scenario scenario;
  SampledPlantOptions options;
  detail::PlantBetweenSamples<double> plant;
};

SampledPlant::SampledPlant(const Scenario& scenario, const SampledPlantOptions& options) {
  if (const std::string problem = scenario.validate(); !problem.empty()) throw InputError(problem);
  impl_ = std::make_unique<Impl>(scenario, options);
}

SampledPlant::~SampledPlant() = default;
SampledPlant::SampledPlant(SampledPlant&&) noexcept = default;
SampledPlant& SampledPlant::operator=(SampledPlant&&) noexcept = default;

void SampledPlant::reset() {
  const Scenario scenario = impl_->scenario;
  const SampledPlantOptions options = impl_->options;
  impl_ = std::make_unique<Impl>(scenario, options);
}

SimulationStatus SampledPlant::advance(const Vec6& U_ref, double t_to_s) {
  detail::PlantBetweenSamples<double>& p = impl_->plant;
  if (p.status() != SimulationStatus::kOk) return p.status();
  if (!std::isfinite(t_to_s) || !(t_to_s > p.t()))
    throw InputError("SampledPlant::advance: expected an end time after " + std::to_string(p.t()) +
                     " s, got " + std::to_string(t_to_s));
  return p.advance(U_ref, t_to_s);
}

double SampledPlant::time_s() const { return impl_->plant.t(); }

std::array<RobotState, 3> SampledPlant::robots() const {
  std::array<RobotState, 3> r;
  const double* y = impl_->plant.y().data();
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 5; ++k) r[i](k) = y[5 * i + k];
  return r;
}

Metrics SampledPlant::metrics() const { return impl_->plant.metrics(); }
const Phi& SampledPlant::plant_phi() const { return impl_->plant.plant_phi(); }
const Scenario& SampledPlant::scenario() const { return impl_->scenario; }
SimulationStatus SampledPlant::status() const { return impl_->plant.status(); }
const std::string& SampledPlant::message() const { return impl_->plant.message(); }
double SampledPlant::failure_time_s() const { return impl_->plant.failure_time_s(); }
long SampledPlant::steps() const { return impl_->plant.steps(); }
long SampledPlant::rhs_evaluations() const { return impl_->plant.rhs_evaluations(); }
long SampledPlant::restarts() const { return impl_->plant.restarts(); }

}  // namespace formtune
