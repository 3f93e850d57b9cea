#include "formtune/controllers/sampled_controller.hpp"

#include <cmath>

#include "formtune/models/errors.hpp"

namespace formtune {

namespace {

/// Empty if `robots` states are the `expected` number.
std::string robot_count_problem(std::size_t robots, int expected) {
  if (static_cast<int>(robots) == expected) return {};
  return "robots: expected the states of " + std::to_string(expected) + " robots, got " +
         std::to_string(robots);
}

template <int D>
void fill_state(std::span<const RobotState> robots, FormationStateT<double, D>& x) {
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const int k = static_cast<int>(i);
    x.h(2 * k) = robots[i](0);
    x.h(2 * k + 1) = robots[i](1);
    x.psi(k) = robots[i](2);
    x.U(2 * k) = robots[i](3);
    x.U(2 * k + 1) = robots[i](4);
  }
}

}  // namespace

template <int D>
FormationStateT<double, D> formation_state(std::span<const RobotState> robots) {
  const int expected = D == kTriangle ? 3 : static_cast<int>(robots.size());
  if (const std::string bad = robot_count_problem(robots.size(), expected); !bad.empty())
    throw InputError(bad);
  if (robots.size() > static_cast<std::size_t>(kMaxRobots))
    throw InputError("robots: at most " + std::to_string(kMaxRobots) + " robots, got " +
                     std::to_string(robots.size()));
  FormationStateT<double, D> x(static_cast<int>(robots.size()));
  fill_state<D>(robots, x);
  return x;
}
template FormationStateT<double, kTriangle> formation_state<kTriangle>(std::span<const RobotState>);
template FormationStateT<double, kAnyFormation> formation_state<kAnyFormation>(
    std::span<const RobotState>);

template <int D>
SampledControllerT<D>::SampledControllerT(const CascadeConfig& config, double sample_time_s)
    : cascade_(config),
      sample_time_s_(sample_time_s),
      state_(2 * config.robots),
      out_(2 * config.robots),
      x_(config.robots) {
  const bool triangle = config.formation == FormationModel::kTriangle;
  if (triangle != (D == kTriangle))
    throw InputError(triangle ? "SampledControllerN: expected a virtual-structure configuration "
                                "(reference.shape); the triangle's is run by SampledController"
                              : "SampledController: expected the triangle's configuration; a "
                                "virtual structure (reference.shape) is run by SampledControllerN");
  if (!(std::isfinite(sample_time_s) && sample_time_s > 0.0))
    throw InputError("sample_time: expected a number > 0, got " + std::to_string(sample_time_s));
}

template <int D>
void SampledControllerT<D>::reset() {
  const int n = 2 * cascade_.config().robots;
  state_ = SampledLawState<double, D>(n);
  last_time_s_ = 0.0;
  status_ = Status::kOk;
  out_ = Output(n);
}

template <int D>
const typename SampledControllerT<D>::Output& SampledControllerT<D>::step(
    double t_k_s, std::span<const RobotState> robots, const ReferenceSampleT<D>& ref) {
  if (const std::string bad = robot_count_problem(robots.size(), this->robots()); !bad.empty())
    throw InputError(bad);
  fill_state<D>(robots, x_);
  return step(t_k_s, x_, ref);
}

template <int D>
const typename SampledControllerT<D>::Output& SampledControllerT<D>::step(
    double t_k_s, const FormationStateT<double, D>& x, const ReferenceSampleT<D>& ref) {
  if (status_ != Status::kOk) return out_;  // latched until reset()
  if (x.h.size() != 2 * robots() || ref.q_d.size() != 2 * robots())
    throw InputError("robots: expected the states and the reference of " +
                     std::to_string(robots()) + " robots");
  last_time_s_ = t_k_s;
  Output& out = out_;
  if (!sampled_law_step<double>(cascade_, cascade_.config().gains, sample_time_s_, x, ref, state_,
                                out)) {
    // A non-finite position or reference also fails the formation's checks
    // (NaN compares as degenerate): it is the documented non-finite case,
    // told apart here, off the hot path.
    const bool finite = x.h.allFinite() && x.psi.allFinite() && x.U.allFinite() &&
                        ref.q_d.allFinite() && ref.qdot_d.allFinite() && ref.qddot_d.allFinite();
    status_ = finite ? Status::kDegenerateFormation : Status::kNonFiniteCommand;
    out.U_ref.setZero();
    return out;
  }
  if (!out.U_ref.allFinite()) {
    status_ = Status::kNonFiniteCommand;
    out.U_ref.setZero();
  }
  return out;
}

template <int D>
std::string SampledControllerT<D>::failure_reason() const {
  switch (status_) {
    case Status::kOk: return {};
    case Status::kDegenerateFormation:
      return std::string("degenerate formation: ") + describe(out_.degeneracy);
    case Status::kNonFiniteCommand: return "non-finite command";
  }
  return {};
}

template class SampledControllerT<kTriangle>;
template class SampledControllerT<kAnyFormation>;

}  // namespace formtune
