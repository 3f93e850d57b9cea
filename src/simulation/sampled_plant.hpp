// The simulated robots as a plant you step (docs/model.md §5.2, §5.3): the
// three robots of a scenario and the metric integrals of docs/model.md §6,
// advanced one sample at a time under a held command, for co-simulation and
// hardware-in-the-loop (the robots are real, or the controller is).
//
//   SampledPlant plant(scenario);
//   SampledController controller(cascade_config(scenario), Ts);
//   for (long k = 0; k < N; ++k) {
//     const double t_k = k * Ts;
//     const ControlOutput& u = controller.step(t_k, plant.robots(),
//                                              evaluate_reference(scenario.reference, t_k));
//     if (!controller.ok()) break;
//     if (plant.advance(u.U_ref, k + 1 == N ? T : (k + 1) * Ts) != SimulationStatus::kOk) break;
//   }
//   plant.metrics();  // == simulate(scenario).metrics, bit for bit
//
// That loop is what `formtune simulate` runs in sampled mode (simulator.cpp).
// Between two calls the 15 robot states and the 19 metric integrals are
// integrated by the sampled mode's Dormand–Prince 5(4) with the scenario's
// rtol/atol under the same error control; each advance() restarts it (the
// command jumped). The plant parameters become the disturbed ones at the
// scenario's disturbance time, splitting an interval there (docs/model.md §5.3).
// advance() allocates nothing. Not thread-safe; independent plants are.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <span>
#include <vector>
#include <string>

#include "formtune/simulation/scenario.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune {

struct SampledPlantOptions {
  /// Seen at every right-hand-side evaluation: when it becomes true,
  /// advance() stops at once with kInterrupted.
  const std::atomic<bool>* stop = nullptr;
  /// More than this many integrator steps in all (since construction or
  /// reset) fails advance() as an integrator failure ("too much work");
  /// 0: only the bound of 200000 steps per advance().
  long max_steps = 0;
};

class SampledPlant {
 public:
  /// The robots at scenario.initial, the metric integrals at 0, at t = 0.
  /// The scenario is copied. Throws InputError if it is invalid
  /// (Scenario::validate). Its controller and sample time are not used.
  explicit SampledPlant(const Scenario& scenario, const SampledPlantOptions& options = {});
  ~SampledPlant();
  SampledPlant(SampledPlant&&) noexcept;
  SampledPlant& operator=(SampledPlant&&) noexcept;

  /// Back to t = 0 with the initial states, zero metrics, the undisturbed
  /// plant (unless the disturbance starts at 0), status ok, statistics 0.
  void reset();

  /// Holds U_ref = [u_ref1 w_ref1 … u_refN w_refN] (2 N values) on
  /// [time_s(), t_to_s] and integrates the robots and the metrics to t_to_s
  /// exactly. With the scenario's robot.delay > 0 the command given now
  /// reaches the robots at time_s() + delay (the robots hold the earlier
  /// ones until then, zero before the first arrives; an arrival within
  /// 1e-9 sample times of t_to_s takes effect at t_to_s), as in
  /// docs/model.md §5.2. A disturbance time inside the interval splits it; one within
  /// 1e-9 sample times of either end takes effect at that end (the sample
  /// time is the scenario's simulation.sample_time, or t_to_s - time_s() if
  /// it has none). Returns status(); after a failure the plant stays where
  /// it stopped and every further advance() returns the same status until
  /// reset(). Throws InputError if t_to_s <= time_s() or is not finite, or
  /// U_ref does not hold 2 N values.
  SimulationStatus advance(std::span<const double> U_ref, double t_to_s);
  SimulationStatus advance(const Vec6& U_ref, double t_to_s) {
    return advance(std::span<const double>(U_ref.data(), 6), t_to_s);
  }

  double time_s() const;
  /// The number of robots N (3 for the triangle).
  int robot_count() const;
  /// [x y psi u w] of robots 1 … N at time_s(): what the robots' sensors
  /// would measure.
  std::vector<RobotState> robots() const;
  /// The same into `out` (N states; allocates nothing). Throws InputError if
  /// out does not hold N.
  void read_robots(std::span<RobotState> out) const;
  /// The integrals of docs/model.md §6 over [0, time_s()].
  Metrics metrics() const;
  /// The plant's parameters now (disturbed after the disturbance time).
  const Phi& plant_phi() const;
  const Scenario& scenario() const;

  SimulationStatus status() const;
  bool ok() const { return status() == SimulationStatus::kOk; }
  /// Empty when ok; else "t = <t> s: <reason>" (docs/model.md §5.4).
  const std::string& message() const;
  double failure_time_s() const;

  long steps() const;            ///< accepted integrator steps, summed over advances
  long rhs_evaluations() const;  ///< right-hand-side evaluations
  long restarts() const;         ///< integrator (re)starts: one per advance, two if split

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace formtune
