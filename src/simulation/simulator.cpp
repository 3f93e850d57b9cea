#include "formtune/simulation/simulator.hpp"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "formtune/models/errors.hpp"
#include "formtune/simulation/detail/absolute_integrals.hpp"
#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/simulation/detail/continuous_segments.hpp"
#include "formtune/simulation/detail/cvodes_problem.hpp"
#include "formtune/simulation/sampled_plant.hpp"
#include "formtune/controllers/sampled_controller.hpp"

namespace formtune {

const char* status_name(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kOk: return "ok";
    case SimulationStatus::kDegenerateFormation: return "degenerate_formation";
    case SimulationStatus::kIntegratorFailure: return "integrator_failure";
    case SimulationStatus::kNonFinite: return "non_finite";
    case SimulationStatus::kInterrupted: return "interrupted";
    case SimulationStatus::kDiverged: return "diverged";
  }
  return "unknown";
}

namespace {

using detail::ClosedLoop;
using detail::failure_message;
using detail::kLoopStates;
using detail::kQuadratures;
using detail::kRobotStates;
using detail::time_prefix;
using detail::unpack_robots;

/// The simulator's CVODES problem (cvodes_problem.hpp): the shared owner,
/// stepped one internal step at a time, with its dense output.
class Cvodes : public detail::CvodesProblem {
 public:
  Cvodes() : CvodesProblem(kQuadratures) {}

  /// Takes one internal step toward t_stop, never past it (CV_ONE_STEP):
  /// the steps are those of one CV_NORMAL call to t_stop, whatever the
  /// caller reads in between (trace rows interpolate, they do not stop the
  /// integrator). Returns the CVODE flag; t_reached is the step's end, and
  /// y() and yQ() hold the solution there (IAE and ITAE are accumulated
  /// from the quadratures at every step).
  int step(double t_stop, double& t_reached) {
    const int flag = solve(t_stop, t_reached, CV_ONE_STEP);
    if (flag >= 0) CVodeGetQuad(memory(), &t_reached, yQ_vector());
    return flag;
  }
  /// The solution at t inside the last step (CVODES's dense output).
  void interpolate(double t, double* y_out) {
    N_Vector v = N_VMake_Serial(kLoopStates, y_out, context());
    const int flag = CVodeGetDky(memory(), t, 0, v);
    N_VDestroy(v);
    check(flag, "CVodeGetDky");
  }
};

/// CVODES adapters onto the array right-hand sides of ClosedLoop (an
/// exception waits in the problem's guard: cvodes_problem.hpp).
int cvodes_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
  return detail::cvodes_callback<ClosedLoop>(user, [&](ClosedLoop& loop) {
    return loop.continuous_rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)) ? 0 : -1;
  });
}
int cvodes_quad(sunrealtype t, N_Vector y, N_Vector yQdot, void* user) {
  return detail::cvodes_callback<ClosedLoop>(user, [&](ClosedLoop& loop) {
    return loop.quadrature_rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yQdot)) ? 0 : -1;
  });
}

void fill_final(SimulationResult& result, const double* y, const double* yQ,
                const detail::AbsoluteIntegrals& absolute, double t) {
  const FormationState x = unpack_robots(y);
  result.final_time_s = t;
  result.final_q = formation_q<double>(x.h);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 5; ++k) result.final_robots[i](k) = y[5 * i + k];
  result.metrics.ise = Eigen::Map<const Vec6>(yQ);
  result.metrics.iae = absolute.iae();
  result.metrics.itae = absolute.itae();
  result.metrics.effort = yQ[detail::kEffortIntegral];
}

/// q~ at (t, y) of the continuous loop's state (docs/model.md §2.6).
Vec6 formation_error_at(const Scenario& s, double t, const double* y) {
  return detail::formation_error<double>(s.reference, t, unpack_robots(y).h);
}

TraceSample trace_sample(double t, const std::array<RobotState, 3>& robots,
                         const ControlOutput& out, const ReferenceSample& ref) {
  TraceSample s;
  s.t_s = t;
  s.q = out.q;
  s.q_d = ref.q_d;
  s.robots = robots;
  s.U_c = out.U_c;
  s.U_ref = out.U_ref;
  return s;
}

TraceSample trace_sample(double t, const double* y, const ControlOutput& out,
                         const ReferenceSample& ref) {
  std::array<RobotState, 3> robots;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 5; ++k) robots[i](k) = y[5 * i + k];
  TraceSample sample = trace_sample(t, robots, out, ref);
  sample.z_F = Eigen::Map<const Vec6>(y + kRobotStates);
  sample.z_V = Eigen::Map<const Vec6>(y + kRobotStates + 6);
  return sample;
}

bool stop_requested(const SimulateOptions& o) {
  return o.stop && o.stop->load(std::memory_order_relaxed);
}

void load_initial(const Scenario& s, double* y) {
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 5; ++k) y[5 * i + k] = s.initial[i](k);
}

void simulate_continuous(const Scenario& s, const SimulateOptions& opt, SimulationResult& result) {
  ClosedLoop loop(s);
  loop.stop_ = opt.stop;
  Cvodes cv;
  load_initial(s, cv.y());
  cv.init(&cvodes_rhs, &cvodes_quad, &loop, s.simulation.rtol, s.simulation.atol);
  const double T = s.simulation.duration_s;

  // Trace rows are read from the dense output between steps: they never
  // change the steps (SimulateOptions::record_trace).
  std::array<double, kLoopStates> y_row{};
  auto record = [&](double t, const double* y) {
    ControlOutput out;
    loop.observe(t, y, out);
    result.trace.push_back(trace_sample(t, y, out, evaluate_reference(s.reference, t)));
  };
  long next_trace = 0;
  const double dt_trace = opt.trace_interval_s;
  if (opt.record_trace) {
    record(0.0, cv.y());
    next_trace = 1;
  }

  detail::AbsoluteIntegrals absolute;
  {
    const Vec6 e0 = formation_error_at(s, 0.0, cv.y());
    absolute.start(0.0, e0.data(), cv.yQ() + detail::kSignedErrorIntegrals,
                   cv.yQ() + detail::kTimedSignedErrorIntegrals);
  }
  // After every step: IAE and ITAE from the quadratures there, and the trace
  // rows inside the step.
  auto on_step = [&](double t_before, double t) {
    {
      const Vec6 e = formation_error_at(s, t, cv.y());
      absolute.step(t, e.data(), cv.yQ() + detail::kSignedErrorIntegrals,
                    cv.yQ() + detail::kTimedSignedErrorIntegrals);
    }
    while (opt.record_trace) {
      const double t_row = static_cast<double>(next_trace) * dt_trace;
      if (t_row > t + 1e-9 * dt_trace || t_row > T) break;
      if (t_row >= t_before) {  // inside this step: interpolated
        const double t_at = std::min(t_row, t);
        if (t_at == t)
          record(t, cv.y());
        else {
          cv.interpolate(t_at, y_row.data());
          record(t_row, y_row.data());
        }
      }
      ++next_trace;
    }
  };
  if (!detail::integrate_segments(cv, loop, s, opt, result, on_step)) return;
  if (opt.record_trace && result.trace.back().t_s < T - 1e-9 * dt_trace) record(T, cv.y());
  fill_final(result, cv.y(), cv.yQ(), absolute, T);
}

// docs/model.md §5.2: controller step at t_k, plant advance to t_k+1 under
// the held command, repeat — the same two objects a co-simulation or a
// robot-side loop uses (sampled_controller.hpp, sampled_plant.hpp).
void simulate_sampled(const Scenario& s, const SimulateOptions& opt, SimulationResult& result) {
  SampledPlantOptions plant_options;
  plant_options.stop = opt.stop;
  plant_options.max_steps = opt.max_steps;
  SampledPlant plant(s, plant_options);
  const double T = s.simulation.duration_s;
  const double Ts = *s.simulation.sample_time_s;
  SampledController controller(cascade_config(s), Ts);
  const long N = std::lround(T / Ts);

  auto finish_stats = [&] {
    result.steps = plant.steps();
    result.rhs_evaluations = plant.rhs_evaluations();
    result.restarts = plant.restarts();
  };
  auto fail_at = [&](SimulationStatus status, double t, const std::string& reason) {
    result.status = status;
    result.failure_time_s = t;
    result.message = failure_message(status, t, reason);
    finish_stats();
  };

  detail::RhsFailure bounds;
  bounds.set_bounds(s.simulation);
  std::array<double, kRobotStates> y_k{};
  for (long k = 0; k < N; ++k) {
    const double t_k = k * Ts;
    const double t_next = (k == N - 1) ? T : (k + 1) * Ts;
    if (stop_requested(opt)) return fail_at(SimulationStatus::kInterrupted, t_k, "interrupted");

    const std::array<RobotState, 3> robots = plant.robots();
    const ReferenceSample ref = evaluate_reference(s.reference, t_k);
    const ControlOutput& out = controller.step(t_k, robots, ref);
    if (!controller.ok())
      return fail_at(controller.status() == SampledController::Status::kDegenerateFormation
                         ? SimulationStatus::kDegenerateFormation
                         : SimulationStatus::kNonFinite,
                     t_k, controller.failure_reason());
    // docs/model.md §5.4: the robots' speeds and the command at the sample.
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 5; ++k) y_k[5 * i + k] = robots[i](k);
    if (!bounds.bounded(t_k, y_k.data(), out.U_ref))
      return fail_at(SimulationStatus::kDiverged, t_k, bounds.failure_reason_);
    if (opt.record_trace) {
      result.trace.push_back(trace_sample(t_k, robots, out, ref));
      result.trace.back().z_F = controller.z_F();
      result.trace.back().z_V = controller.z_V();
    }

    // The plant delays the command by robot.delay itself (sampled_plant.hpp).
    plant.advance(out.U_ref, t_next);
    if (plant.status() != SimulationStatus::kOk) {
      result.status = plant.status();
      result.failure_time_s = plant.failure_time_s();
      result.message = plant.message();
      finish_stats();
      return;
    }
  }
  finish_stats();
  const std::array<RobotState, 3> robots = plant.robots();
  if (opt.record_trace) {
    // The command is evaluated at t_k only; the last row repeats the held one.
    ControlOutput last = controller.output();
    last.q = formation_q<double>(formation_state(robots).h);
    result.trace.push_back(trace_sample(T, robots, last, evaluate_reference(s.reference, T)));
    result.trace.back().z_F = controller.z_F();
    result.trace.back().z_V = controller.z_V();
  }
  result.final_time_s = T;
  result.final_robots = robots;
  result.final_q = formation_q<double>(formation_state(robots).h);
  result.metrics = plant.metrics();
}

}  // namespace

std::string trace_size_problem(const Scenario& scenario, const SimulateOptions& options) {
  if (!options.record_trace) return {};
  const double T = scenario.simulation.duration_s;
  double rows = 0.0;
  if (scenario.simulation.sample_time_s) {
    rows = T / *scenario.simulation.sample_time_s + 1.0;
  } else {
    if (!(std::isfinite(options.trace_interval_s) && options.trace_interval_s > 0.0))
      return "expected a trace interval that is a finite number > 0";
    rows = T / options.trace_interval_s + 2.0;
  }
  if (rows <= kMaxTraceRows) return {};
  std::ostringstream os;
  os.precision(6);
  os << "a trace of " << rows << " rows, more than the limit of " << kMaxTraceRows
     << " (about 320 bytes each in memory); choose a longer interval";
  return os.str();
}

SimulationResult simulate(const Scenario& scenario, const SimulateOptions& options) {
  if (const std::string problem = scenario.validate(); !problem.empty()) throw InputError(problem);
  if (const std::string problem = trace_size_problem(scenario, options); !problem.empty())
    throw InputError("trace: " + problem);
  SimulationResult result;
  result.controller = cascade_name(scenario.controller.kind);
  result.sampled = scenario.simulation.sample_time_s.has_value();
  if (result.sampled)
    simulate_sampled(scenario, options, result);
  else
    simulate_continuous(scenario, options, result);
  detail::add_start_hint(scenario, result);
  if (result.ok()) {
    const Metrics& m = result.metrics;
    if (!m.ise.allFinite() || !m.iae.allFinite() || !m.itae.allFinite() ||
        !std::isfinite(m.effort)) {
      result.status = SimulationStatus::kNonFinite;
      result.failure_time_s = scenario.simulation.duration_s;
      result.message = time_prefix(result.failure_time_s) + "non-finite metric";
    }
  }
  return result;
}

}  // namespace formtune
