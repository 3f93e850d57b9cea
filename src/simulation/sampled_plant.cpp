#include "formtune/simulation/sampled_plant.hpp"

#include <cmath>
#include <optional>
#include <vector>

#include "formtune/models/errors.hpp"
#include "formtune/simulation/detail/absolute_integrals.hpp"
#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/simulation/detail/disturbance_schedule.hpp"
#include "formtune/simulation/detail/dormand_prince.hpp"

namespace formtune {

namespace {

using Integrator = detail::DormandPrince<detail::kSampledStates>;

}  // namespace

struct SampledPlant::Impl {
  Impl(const Scenario& s, const PlantOptions& o)
      : scenario(s),
        options(o),
        // Between samples the plant is smooth and not stiff under the held
        // command: an explicit one-step method restarts at no cost (measured
        // on paper-exp1 pd-smcv, Ts = 0.1: CVODES BDF 121 ms, Adams 55 ms,
        // ARKODE ERKStep Dormand–Prince 26 ms; see dormand_prince.hpp).
        rk(s.simulation.rtol, s.simulation.atol, detail::kMaxStepsPerCall),
        schedule(s),
        rhs(scenario.reference, s.robot.a_m, schedule.plant_phi_before) {
    rhs.stop_ = o.stop;
    rhs.set_bounds(s.simulation);  // divergence (docs/model.md §5.4)
    load_initial();
    // Commands in flight (robot.delay): about delay / Ts of them, so that
    // advancing sample by sample allocates nothing.
    if (s.robot.delay_s > 0.0 && s.simulation.sample_time_s)
      in_flight.resize(
          static_cast<std::size_t>(std::ceil(s.robot.delay_s / *s.simulation.sample_time_s)) + 3);
  }

  /// The held command U on [t, t_to], split at the disturbance (docs/model.md §5.3).
  SimulationStatus hold(const Vec6& U, double t_to, double Ts) {
    rhs.held_U_ref_ = U;
    // A disturbance within a rounding error of the interval's start takes
    // effect there, one inside it splits it.
    if (td && *td <= t + 1e-9 * Ts) disturb();
    if (td && *td < t_to - 1e-9 * Ts) {
      if (!integrate_to(*td)) return status;
      disturb();
    }
    integrate_to(t_to);
    return status;
  }

  struct Command {
    double arrival_s;
    Vec6 U_ref;
  };
  const Command& front() const { return in_flight[head]; }
  void pop() {
    head = (head + 1) % in_flight.size();
    --count;
  }
  void push(const Command& c) {
    if (count == in_flight.size()) {  // more in flight than delay / Ts (shorter intervals)
      std::vector<Command> grown(2 * in_flight.size() + 1);
      for (std::size_t i = 0; i < count; ++i) grown[i] = in_flight[(head + i) % in_flight.size()];
      in_flight = std::move(grown);
      head = 0;
    }
    in_flight[(head + count) % in_flight.size()] = c;
    ++count;
  }

  /// robot.delay (docs/model.md §5.2): the command given at t arrives at
  /// t + delay; the interval is integrated in pieces between the arrivals,
  /// and an arrival within 1e-9 Ts of the interval's end takes effect there.
  SimulationStatus advance_delayed(const Vec6& U, double t_next, double Ts) {
    push({t + scenario.robot.delay_s, U});
    while (count > 0 && front().arrival_s <= t_next + 1e-9 * Ts) {
      const double arrival = front().arrival_s;
      if (arrival > t + 1e-9 * Ts && arrival < t_next - 1e-9 * Ts &&
          hold(applied, arrival, Ts) != SimulationStatus::kOk)
        break;
      if (arrival >= t_next - 1e-9 * Ts) break;  // takes effect at the next sample
      applied = front().U_ref;
      pop();
    }
    if (status == SimulationStatus::kOk) hold(applied, t_next, Ts);
    if (count > 0 && front().arrival_s <= t_next + 1e-9 * Ts) {
      applied = front().U_ref;
      pop();
    }
    return status;
  }

  void load_initial() {
    rk.y().fill(0.0);
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 5; ++k) rk.y()[5 * i + k] = scenario.initial[i](k);
    td = schedule.switch_time;
    // IAE and ITAE start from the first segment's first derivative (q~ at
    // t = 0), which the integrator reports as a step of length 0.
  }

  void fail(SimulationStatus s, double t, const std::string& reason) {
    status = s;
    failure_time_s = t;
    message = detail::failure_message(s, t, reason);
  }

  /// One segment from the current time to t_to under the held command.
  bool integrate_to(double t_to) {
    rk.restart(t);
    const Integrator::Status st = rk.advance(
        t_to, [this](double tt, const double* y, double* ydot) { return rhs(tt, y, ydot); },
        [this](double tt, const Integrator::State& y, const Integrator::State& ydot) {
          // ydot's signed-integral rows are q~ at the step's end (or start).
          absolute.step(tt, ydot.data() + kE, y.data() + kE, y.data() + kF);
        });
    if (st != Integrator::Status::kOk) {
      if (rhs.failure_status_ != SimulationStatus::kOk)
        fail(rhs.failure_status_, rhs.failure_time_, rhs.failure_reason_);
      else
        fail(SimulationStatus::kIntegratorFailure, rk.t(),
             st == Integrator::Status::kTooManySteps
                 ? "integrator failure (too many steps between samples)"
                 : "integrator failure (step size too small)");
      t = rk.t();
      return false;
    }
    t = t_to;
    if (options.max_steps > 0 && rk.steps() > options.max_steps) {
      fail(SimulationStatus::kIntegratorFailure, t_to, detail::too_much_work(options.max_steps));
      return false;
    }
    return true;
  }

  void disturb() {
    rhs.phi_plant_ = schedule.plant_phi_after;
    td.reset();
  }

  Scenario scenario;
  PlantOptions options;
  // Where ∫ q~ and ∫ t q~ sit in the state (closed_loop.hpp).
  static constexpr int kE = detail::kRobotStates + detail::kSignedErrorIntegrals,
                       kF = detail::kRobotStates + detail::kTimedSignedErrorIntegrals;
  Integrator rk;
  detail::DisturbanceSchedule schedule;
  detail::SampledPlantRhs rhs;
  detail::AbsoluteIntegrals absolute;  ///< IAE and ITAE, step by step
  std::optional<double> td;            ///< disturbance time still to come
  std::vector<Command> in_flight;      ///< ring buffer of delayed commands
  std::size_t head = 0, count = 0;
  Vec6 applied = Vec6::Zero();  ///< the delayed command the plant holds
  double t = 0.0;
  SimulationStatus status = SimulationStatus::kOk;
  std::string message;
  double failure_time_s = 0.0;
};

SampledPlant::SampledPlant(const Scenario& scenario, const PlantOptions& options) {
  if (const std::string problem = scenario.validate(); !problem.empty()) throw InputError(problem);
  impl_ = std::make_unique<Impl>(scenario, options);
}

SampledPlant::~SampledPlant() = default;
SampledPlant::SampledPlant(SampledPlant&&) noexcept = default;
SampledPlant& SampledPlant::operator=(SampledPlant&&) noexcept = default;

void SampledPlant::reset() {
  const Scenario scenario = impl_->scenario;
  const PlantOptions options = impl_->options;
  impl_ = std::make_unique<Impl>(scenario, options);
}

SimulationStatus SampledPlant::advance(const Vec6& U_ref, double t_to_s) {
  Impl& p = *impl_;
  if (p.status != SimulationStatus::kOk) return p.status;
  if (!std::isfinite(t_to_s) || !(t_to_s > p.t))
    throw InputError("SampledPlant::advance: expected an end time after " + std::to_string(p.t) +
                     " s, got " + std::to_string(t_to_s));
  if (!U_ref.allFinite()) {
    p.fail(SimulationStatus::kNonFinite, p.t, "non-finite command");
    return p.status;
  }
  const double Ts = p.scenario.simulation.sample_time_s.value_or(t_to_s - p.t);
  if (p.scenario.robot.delay_s > 0.0) return p.advance_delayed(U_ref, t_to_s, Ts);
  return p.hold(U_ref, t_to_s, Ts);
}

double SampledPlant::time_s() const { return impl_->t; }

std::array<RobotState, 3> SampledPlant::robots() const {
  std::array<RobotState, 3> r;
  const double* y = impl_->rk.y().data();
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 5; ++k) r[i](k) = y[5 * i + k];
  return r;
}

Metrics SampledPlant::metrics() const {
  const double* yQ = impl_->rk.y().data() + detail::kRobotStates;
  Metrics m;
  for (int j = 0; j < 6; ++j) m.ise(j) = yQ[j];
  m.iae = impl_->absolute.iae();
  m.itae = impl_->absolute.itae();
  m.effort = yQ[detail::kEffortIntegral];
  return m;
}

const Phi& SampledPlant::plant_phi() const { return impl_->rhs.phi_plant_; }
const Scenario& SampledPlant::scenario() const { return impl_->scenario; }
SimulationStatus SampledPlant::status() const { return impl_->status; }
const std::string& SampledPlant::message() const { return impl_->message; }
double SampledPlant::failure_time_s() const { return impl_->failure_time_s; }
long SampledPlant::steps() const { return impl_->rk.steps(); }
long SampledPlant::rhs_evaluations() const { return impl_->rk.rhs_evaluations(); }
long SampledPlant::restarts() const { return impl_->rk.restarts(); }

}  // namespace formtune
