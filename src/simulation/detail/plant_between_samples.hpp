// The sampled mode's plant (docs/model.md §5.2, §5.3, §6) on any scalar S:
// the three robots and the 19 metric integrals integrated from one sample
// to the next under the held command (zero-order hold), with the command
// dead time robot.delay if any, the disturbance's switch of the plant's
// parameters (disturbance_schedule.hpp) and IAE and ITAE accumulated step by
// step (absolute_integrals.hpp). The one implementation behind SampledPlant
// (on double, which the simulator's sampled mode steps) and the gradient's
// sampled pass (sensitivity.cpp, on Jets): on a Jet every step size, accept
// decision, failure test and the IAE/ITAE bookkeeping read the values only,
// so the values take the simulator's path and the dual parts are the exact
// derivative of the discrete map those steps define (dormand_prince.hpp).
// Internal to formtune_simulation. advance() allocates nothing.
#pragma once

#include <atomic>
#include <cmath>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "formtune/simulation/detail/absolute_integrals.hpp"
#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/simulation/detail/disturbance_schedule.hpp"
#include "formtune/simulation/detail/dormand_prince.hpp"

namespace formtune::detail {

template <typename S, int D = kTriangle>
class PlantBetweenSamples {
 public:
  using Integrator = DormandPrince<D == kTriangle ? kSampledStates : kDynamicStates, S>;
  using Vec = QVecT<S, D>;
  using State = typename Integrator::State;

  /// The robots at s.initial, the metric integrals at 0, at t = 0, with the
  /// plant's parameters of the schedule's start. `stop` is seen at every
  /// right-hand-side evaluation; more than `max_steps` steps in all (0: no
  /// bound but the 200000 per advance) fail an advance as too much work.
  PlantBetweenSamples(const Scenario& s, const std::atomic<bool>* stop, long max_steps)
      : layout_{static_cast<int>(s.initial.size())},
        schedule_(s),
        // Between samples the plant is smooth and not stiff under the held
        // command: an explicit one-step method restarts at no cost (measured
        // on paper-exp1 pd-smcv, Ts = 0.1: CVODES BDF 121 ms, Adams 55 ms,
        // ARKODE ERKStep Dormand–Prince 26 ms; see dormand_prince.hpp).
        rk_(s.simulation.rtol, s.simulation.atol, kMaxStepsPerCall, layout_.sampled_states()),
        rhs_(s.reference, s.robot.a_m, schedule_.plant_phi_before, layout_.robots),
        absolute_(layout_.q()),
        td_(schedule_.switch_time),
        delay_s_(s.robot.delay_s),
        sample_time_s_(s.simulation.sample_time_s),
        max_steps_(max_steps),
        applied_(zero_vector<Vec>(layout_.q())) {
    rhs_.stop_ = stop;
    rhs_.set_bounds(s.simulation);  // divergence (docs/model.md §5.4)
    for (S& v : rk_.y()) v = S(0.0);
    for (int i = 0; i < layout_.robots; ++i)
      for (int k = 0; k < 5; ++k) rk_.y()[5 * i + k] = S(s.initial[i](k));
    // IAE and ITAE start from the first segment's first derivative (q~ at
    // t = 0), which the integrator reports as a step of length 0.
    //
    // Commands in flight (robot.delay): about delay / Ts of them, so that
    // advancing sample by sample allocates nothing.
    if (delay_s_ > 0.0 && sample_time_s_)
      in_flight_.resize(static_cast<std::size_t>(std::ceil(delay_s_ / *sample_time_s_)) + 3);
  }

  /// Holds U on [t(), t_to] (after robot.delay, docs/model.md §5.2) and
  /// integrates to t_to exactly, split at the disturbance (§5.3); within
  /// 1e-9 sample times of an end, a disturbance or an arrival takes effect
  /// at that end (the sample time is the scenario's, or the interval if it
  /// has none). A non-finite command fails at once. Returns status();
  /// after a failure the plant stays where it stopped and returns the same
  /// status. The caller ensures t_to > t().
  SimulationStatus advance(const Vec& U, double t_to) {
    if (status_ != SimulationStatus::kOk) return status_;
    if (!all_values_finite(U)) {
      fail(SimulationStatus::kNonFinite, t_, "non-finite command");
      return status_;
    }
    const double Ts = sample_time_s_.value_or(t_to - t_);
    if (delay_s_ > 0.0) return advance_delayed(U, t_to, Ts);
    return hold(U, t_to, Ts);
  }

  double t() const { return t_; }
  /// The robots (5 N) and the metric integrals (6 N + 1) at t() (closed_loop.hpp).
  const State& y() const { return rk_.y(); }
  /// The integrals of docs/model.md §6 over [0, t()], from the values.
  Metrics metrics() const {
    const S* yQ = rk_.y().data() + layout_.robot_states();
    Metrics m(layout_.q());
    for (int j = 0; j < layout_.q(); ++j) m.ise(j) = scalar_value(yQ[j]);
    m.iae = absolute_.iae();
    m.itae = absolute_.itae();
    m.effort = scalar_value(yQ[layout_.effort_integral()]);
    return m;
  }
  /// The plant's parameters now (disturbed after the disturbance time).
  const Phi& plant_phi() const { return rhs_.phi_plant_; }

  SimulationStatus status() const { return status_; }
  const std::string& message() const { return message_; }
  double failure_time_s() const { return failure_time_s_; }
  long steps() const { return rk_.steps(); }
  long rhs_evaluations() const { return rk_.rhs_evaluations(); }
  long restarts() const { return rk_.restarts(); }
  const LoopLayout& layout() const { return layout_; }

 private:
  // Where ∫ q~ and ∫ t q~ sit in the state (closed_loop.hpp).
  int signed_at() const { return layout_.robot_states() + layout_.signed_error_integrals(); }
  int timed_at() const { return layout_.robot_states() + layout_.timed_signed_error_integrals(); }

  /// The held command U on [t, t_to], split at the disturbance (docs/model.md §5.3).
  SimulationStatus hold(const Vec& U, double t_to, double Ts) {
    rhs_.held_U_ref_ = U;
    // A disturbance within a rounding error of the interval's start takes
    // effect there, one inside it splits it.
    if (td_ && *td_ <= t_ + 1e-9 * Ts) disturb();
    if (td_ && *td_ < t_to - 1e-9 * Ts) {
      if (!integrate_to(*td_)) return status_;
      disturb();
    }
    integrate_to(t_to);
    return status_;
  }

  struct Command {
    double arrival_s;
    Vec U_ref;
  };
  const Command& front() const { return in_flight_[head_]; }
  void pop() {
    head_ = (head_ + 1) % in_flight_.size();
    --count_;
  }
  void push(const Command& c) {
    if (count_ == in_flight_.size()) {  // more in flight than delay / Ts (shorter intervals)
      std::vector<Command> grown(2 * in_flight_.size() + 1);
      for (std::size_t i = 0; i < count_; ++i)
        grown[i] = in_flight_[(head_ + i) % in_flight_.size()];
      in_flight_ = std::move(grown);
      head_ = 0;
    }
    in_flight_[(head_ + count_) % in_flight_.size()] = c;
    ++count_;
  }

  /// robot.delay (docs/model.md §5.2): the command given at t arrives at
  /// t + delay; the interval is integrated in pieces between the arrivals,
  /// and an arrival within 1e-9 Ts of the interval's end takes effect there.
  SimulationStatus advance_delayed(const Vec& U, double t_next, double Ts) {
    push({t_ + delay_s_, U});
    while (count_ > 0 && front().arrival_s <= t_next + 1e-9 * Ts) {
      const double arrival = front().arrival_s;
      if (arrival > t_ + 1e-9 * Ts && arrival < t_next - 1e-9 * Ts &&
          hold(applied_, arrival, Ts) != SimulationStatus::kOk)
        break;
      if (arrival >= t_next - 1e-9 * Ts) break;  // takes effect at the next sample
      applied_ = front().U_ref;
      pop();
    }
    if (status_ == SimulationStatus::kOk) hold(applied_, t_next, Ts);
    if (count_ > 0 && front().arrival_s <= t_next + 1e-9 * Ts) {
      applied_ = front().U_ref;
      pop();
    }
    return status_;
  }

  void fail(SimulationStatus s, double t, const std::string& reason) {
    status_ = s;
    failure_time_s_ = t;
    message_ = failure_message(s, t, reason);
  }

  /// IAE and ITAE after each accepted step, from the signed integrals'
  /// values: ydot's signed-integral rows are q~ at the step's end (or start).
  void on_step(double t, const State& y, const State& ydot) {
    const int kE = signed_at(), kF = timed_at();
    if constexpr (std::is_same_v<S, double>) {
      absolute_.step(t, ydot.data() + kE, y.data() + kE, y.data() + kF);
    } else {
      QVecT<double, D> e = sized_vector<QVecT<double, D>>(layout_.q()), E = e, F = e;
      for (int j = 0; j < layout_.q(); ++j) {
        e(j) = scalar_value(ydot[kE + j]);
        E(j) = scalar_value(y[kE + j]);
        F(j) = scalar_value(y[kF + j]);
      }
      absolute_.step(t, e.data(), E.data(), F.data());
    }
  }

  /// One segment from the current time to t_to under the held command.
  bool integrate_to(double t_to) {
    rk_.restart(t_);
    const typename Integrator::Status st = rk_.advance(
        t_to, [this](double tt, const S* y, S* ydot) { return rhs_(tt, y, ydot); },
        [this](double tt, const State& y, const State& ydot) { on_step(tt, y, ydot); });
    if (st != Integrator::Status::kOk) {
      if (rhs_.failure_status_ != SimulationStatus::kOk)
        fail(rhs_.failure_status_, rhs_.failure_time_, rhs_.failure_reason_);
      else
        fail(SimulationStatus::kIntegratorFailure, rk_.t(),
             st == Integrator::Status::kTooManySteps
                 ? "integrator failure (too many steps between samples)"
                 : "integrator failure (step size too small)");
      t_ = rk_.t();
      return false;
    }
    t_ = t_to;
    if (max_steps_ > 0 && rk_.steps() > max_steps_) {
      fail(SimulationStatus::kIntegratorFailure, t_to, too_much_work(max_steps_));
      return false;
    }
    return true;
  }

  void disturb() {
    rhs_.phi_plant_ = schedule_.plant_phi_after;
    td_.reset();
  }

  LoopLayout layout_;
  DisturbanceSchedule schedule_;
  Integrator rk_;
  SampledPlantRhsT<S, D> rhs_;
  AbsoluteIntegralsT<D> absolute_;  ///< IAE and ITAE, step by step
  std::optional<double> td_;        ///< disturbance time still to come
  double delay_s_;                  ///< robot.delay
  std::optional<double> sample_time_s_;
  long max_steps_;
  std::vector<Command> in_flight_;  ///< ring buffer of delayed commands
  std::size_t head_ = 0, count_ = 0;
  Vec applied_;  ///< the delayed command the plant holds
  double t_ = 0.0;
  SimulationStatus status_ = SimulationStatus::kOk;
  std::string message_;
  double failure_time_s_ = 0.0;
};

}  // namespace formtune::detail
