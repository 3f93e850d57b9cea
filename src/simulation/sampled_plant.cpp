#include "formtune/simulation/sampled_plant.hpp"

#include <cmath>
#include <type_traits>
#include <variant>

#include "formtune/models/errors.hpp"
#include "formtune/simulation/detail/plant_between_samples.hpp"

namespace formtune {

// The plant is detail::PlantBetweenSamples on double, the same template the
// gradient's sampled pass runs on Jets (sensitivity.cpp); this class adds
// the checks of a public API.
struct SampledPlant::Impl {
  using Triangle = detail::PlantBetweenSamples<double, kTriangle>;
  using Any = detail::PlantBetweenSamples<double, kAnyFormation>;

  Impl(const Scenario& s, const SampledPlantOptions& o) : scenario(s), options(o) {
    if (scenario.reference.shape)
      plant.emplace<Any>(scenario, o.stop, o.max_steps);
    else
      plant.emplace<Triangle>(scenario, o.stop, o.max_steps);
  }

  /// f(p) on the plant whichever its formation.
  template <typename F>
  decltype(auto) on(F&& f) {
    return std::visit([&](auto& p) -> decltype(auto) { return f(p); }, plant);
  }
  template <typename F>
  decltype(auto) on(F&& f) const {
    return std::visit([&](const auto& p) -> decltype(auto) { return f(p); }, plant);
  }

  Scenario scenario;
  SampledPlantOptions options;
  std::variant<std::monostate, Triangle, Any> plant;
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

SimulationStatus SampledPlant::advance(std::span<const double> U_ref, double t_to_s) {
  return impl_->on([&](auto& p) -> SimulationStatus {
    if constexpr (std::is_same_v<std::decay_t<decltype(p)>, std::monostate>) {
      return SimulationStatus::kOk;
    } else {
      if (p.status() != SimulationStatus::kOk) return p.status();
      if (!std::isfinite(t_to_s) || !(t_to_s > p.t()))
        throw InputError("SampledPlant::advance: expected an end time after " +
                         std::to_string(p.t()) + " s, got " + std::to_string(t_to_s));
      const int n = p.layout().q();
      if (static_cast<int>(U_ref.size()) != n)
        throw InputError("SampledPlant::advance: expected " + std::to_string(n) +
                         " commands (u_ref, w_ref per robot), got " + std::to_string(U_ref.size()));
      using Vec = typename std::decay_t<decltype(p)>::Vec;
      Vec U = sized_vector<Vec>(n);
      for (int k = 0; k < n; ++k) U(k) = U_ref[static_cast<std::size_t>(k)];
      return p.advance(U, t_to_s);
    }
  });
}

namespace {
/// What every alternative of the plant's variant answers (the monostate
/// never outlives the constructor).
template <typename P, typename F, typename R>
R ask(const P& p, F&& f, R fallback) {
  if constexpr (std::is_same_v<P, std::monostate>)
    return fallback;
  else
    return f(p);
}
}  // namespace

double SampledPlant::time_s() const {
  return impl_->on([](const auto& p) {
    return ask(
        p, [](const auto& q) { return q.t(); }, 0.0);
  });
}

int SampledPlant::robot_count() const { return static_cast<int>(impl_->scenario.initial.size()); }

void SampledPlant::read_robots(std::span<RobotState> out) const {
  const int n = robot_count();
  if (static_cast<int>(out.size()) != n)
    throw InputError("SampledPlant::read_robots: expected room for " + std::to_string(n) +
                     " robots, got " + std::to_string(out.size()));
  const double* y = impl_->on([](const auto& p) {
    return ask(
        p, [](const auto& q) { return q.y().data(); }, static_cast<const double*>(nullptr));
  });
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 5; ++k) out[static_cast<std::size_t>(i)](k) = y[5 * i + k];
}

std::vector<RobotState> SampledPlant::robots() const {
  std::vector<RobotState> r(static_cast<std::size_t>(robot_count()));
  read_robots(r);
  return r;
}

Metrics SampledPlant::metrics() const {
  return impl_->on([](const auto& p) {
    return ask(
        p, [](const auto& q) { return q.metrics(); }, Metrics{});
  });
}
const Phi& SampledPlant::plant_phi() const {
  return *impl_->on([&](const auto& p) {
    return ask(
        p, [](const auto& q) { return &q.plant_phi(); },
        static_cast<const Phi*>(&impl_->scenario.robot.phi));
  });
}
const Scenario& SampledPlant::scenario() const { return impl_->scenario; }
SimulationStatus SampledPlant::status() const {
  return impl_->on([](const auto& p) {
    return ask(
        p, [](const auto& q) { return q.status(); }, SimulationStatus::kOk);
  });
}
const std::string& SampledPlant::message() const {
  static const std::string none;
  return *impl_->on([](const auto& p) {
    return ask(
        p, [](const auto& q) { return &q.message(); }, &none);
  });
}
double SampledPlant::failure_time_s() const {
  return impl_->on([](const auto& p) {
    return ask(
        p, [](const auto& q) { return q.failure_time_s(); }, 0.0);
  });
}
long SampledPlant::steps() const {
  return impl_->on([](const auto& p) {
    return ask(
        p, [](const auto& q) { return q.steps(); }, 0L);
  });
}
long SampledPlant::rhs_evaluations() const {
  return impl_->on([](const auto& p) {
    return ask(
        p, [](const auto& q) { return q.rhs_evaluations(); }, 0L);
  });
}
long SampledPlant::restarts() const {
  return impl_->on([](const auto& p) {
    return ask(
        p, [](const auto& q) { return q.restarts(); }, 0L);
  });
}

}  // namespace formtune
