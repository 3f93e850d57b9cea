// The continuous mode's run (docs/model.md §5.1, §5.3, §5.4) as CVODES
// segments: one to the disturbance's switch time and one after it, where the
// plant's parameters change and CVODES restarts, each ending exactly at its
// stop time; the caller's stop flag and the step budget before every step;
// the failure wording. The one driver of the simulator's continuous mode
// (simulator.cpp) and of the gradient's continuous pass (sensitivity.cpp,
// with the forward sensitivities), so that both integrate the same segments
// and end the same way. Internal to formtune_simulation.
#pragma once

#include <cvodes/cvodes.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <string>

#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/simulation/detail/cvodes_problem.hpp"
#include "formtune/simulation/detail/disturbance_schedule.hpp"

namespace formtune::detail {

/// Integrates `loop` on `cv` (a CvodesProblem initialized at t = 0 with the
/// loop's right-hand sides) to the scenario's duration. Problem::step(t_stop,
/// t_reached) takes one internal step toward t_stop and returns CVODE's flag
/// (CV_ONE_STEP: the steps of one CV_NORMAL call to t_stop, whatever the
/// caller reads in between); on_step(t_before, t) runs after every step.
/// Returns true at the end of the run; false with the result's status,
/// failure time and message (docs/model.md §5.4). Either way the result's
/// steps and right-hand-side evaluations are the run's; at the end its
/// restarts too.
template <class Problem, class Loop, class OnStep>
bool integrate_segments(Problem& cv, Loop& loop, const Scenario& s, const SimulateOptions& opt,
                        SimulationResult& result, OnStep&& on_step) {
  const DisturbanceSchedule schedule(s);
  loop.phi_plant_ = schedule.plant_phi_before;
  auto finish_stats = [&] {
    cv.accumulate_stats();
    result.steps = cv.steps();
    result.rhs_evaluations = cv.rhs_evaluations();
  };
  auto fail_at = [&](SimulationStatus status, double t, const std::string& reason) {
    result.status = status;
    result.failure_time_s = t;
    result.message = failure_message(status, t, reason);
    return false;
  };
  const double T = s.simulation.duration_s;
  const std::array<double, 2> segment_ends = {schedule.switch_time.value_or(T), T};
  const int segments = schedule.switch_time ? 2 : 1;
  double t = 0.0;
  for (int segment = 0; segment < segments; ++segment) {
    const double t_end = segment_ends[segment];
    cv.set_stop_time(t_end);
    // The steps one CV_NORMAL call would allow: kMaxStepsPerCall, and what
    // is left of max_steps.
    long allowed = kMaxStepsPerCall;
    if (opt.max_steps > 0) allowed = std::min(allowed, opt.max_steps - cv.steps());
    while (t < t_end) {
      if (opt.stop && opt.stop->load(std::memory_order_relaxed)) {
        finish_stats();
        return fail_at(SimulationStatus::kInterrupted, t, "interrupted");
      }
      if (cv.segment_steps() >= allowed) {
        finish_stats();
        return fail_at(SimulationStatus::kIntegratorFailure, cv.current_time(),
                       opt.max_steps > 0 && cv.steps() >= opt.max_steps
                           ? too_much_work(opt.max_steps)
                           : "integrator failure (too much work: " +
                                 std::to_string(kMaxStepsPerCall) + " steps in one segment)");
      }
      const double t_before = t;
      const int flag = cv.step(t_end, t);
      if (flag < 0) {
        finish_stats();
        // The loop's own failure (a degenerate formation, a divergence, a
        // non-finite value) is why CVODES stopped, if there is one.
        if (loop.failure_status_ != SimulationStatus::kOk)
          return fail_at(loop.failure_status_, loop.failure_time_, loop.failure_reason_);
        return fail_at(SimulationStatus::kIntegratorFailure, cv.current_time(),
                       cv.failure_reason(flag));
      }
      if (flag == CV_TSTOP_RETURN) t = t_end;
      on_step(t_before, t);
    }
    if (segment + 1 < segments) {
      // Experiment 2: the plant changes; phi_model does not. Restart exactly
      // here; the state, the quadratures (and sensitivities) carry on.
      loop.phi_plant_ = schedule.plant_phi_after;
      cv.restart(t_end);
    }
  }
  finish_stats();
  result.restarts = cv.restarts();
  return true;
}

}  // namespace formtune::detail
