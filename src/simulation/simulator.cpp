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

using detail::ClosedLoopT;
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
  explicit Cvodes(const detail::LoopLayout& layout)
      : CvodesProblem(layout.loop_states(), layout.quadratures()) {}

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
    N_Vector v = N_VMake_Serial(states(), y_out, context());
    const int flag = CVodeGetDky(memory(), t, 0, v);
    N_VDestroy(v);
    check(flag, "CVodeGetDky");
  }
};

/// CVODES adapters onto the array right-hand sides of ClosedLoopT (an
/// exception waits in the problem's guard: cvodes_problem.hpp).
template <int D>
int cvodes_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
  return detail::cvodes_callback<ClosedLoopT<D>>(user, [&](ClosedLoopT<D>& loop) {
    return loop.continuous_rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)) ? 0 : -1;
  });
}
template <int D>
int cvodes_quad(sunrealtype t, N_Vector y, N_Vector yQdot, void* user) {
  return detail::cvodes_callback<ClosedLoopT<D>>(user, [&](ClosedLoopT<D>& loop) {
    return loop.quadrature_rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yQdot)) ? 0 : -1;
  });
}

/// The robots' states [x y psi u w] in a state array.
std::vector<RobotState> robots_of_state(const double* y, int robots) {
  std::vector<RobotState> r(static_cast<std::size_t>(robots));
  for (int i = 0; i < robots; ++i)
    for (int k = 0; k < 5; ++k) r[static_cast<std::size_t>(i)](k) = y[5 * i + k];
  return r;
}

/// q of the robots' points (the scenario's cluster space).
Eigen::VectorXd formation_q_of(const Scenario& s, const std::vector<RobotState>& robots) {
  const int n = static_cast<int>(robots.size());
  FormationVec h(2 * n);
  for (int i = 0; i < n; ++i) {
    h(2 * i) = robots[static_cast<std::size_t>(i)](0);
    h(2 * i + 1) = robots[static_cast<std::size_t>(i)](1);
  }
  if (!s.reference.shape) return formation_q<double>(Vec6(h));
  FormationVec q(2 * n);
  cluster_q<double>(h, q);
  return q;
}

template <int D>
void fill_final(const Scenario& s, SimulationResult& result, const double* y, const double* yQ,
                const detail::AbsoluteIntegralsT<D>& absolute, double t) {
  const int robots = static_cast<int>(s.initial.size()), n = 2 * robots;
  result.final_time_s = t;
  result.final_robots = robots_of_state(y, robots);
  result.final_q = formation_q_of(s, result.final_robots);
  result.metrics = Metrics(n);
  result.metrics.ise = Eigen::Map<const Eigen::VectorXd>(yQ, n);
  result.metrics.iae = absolute.iae();
  result.metrics.itae = absolute.itae();
  result.metrics.effort = yQ[detail::LoopLayout{robots}.effort_integral()];
}

/// q~ at (t, y) of the continuous loop's state (docs/model.md §2.6).
template <int D>
QVecT<double, D> formation_error_at(const Scenario& s, double t, const double* y) {
  FormationStateT<double, D> x(static_cast<int>(s.initial.size()));
  unpack_robots(y, x);
  return detail::formation_error<double>(s.reference, t, x.h);
}

template <int D>
TraceSample trace_sample(double t, std::vector<RobotState> robots,
                         const ControlOutputT<double, D>& out, const ReferenceSampleT<D>& ref) {
  TraceSample s;
  s.t_s = t;
  s.q = out.q;
  s.q_d = ref.q_d;
  s.robots = std::move(robots);
  s.U_c = out.U_c;
  s.U_ref = out.U_ref;
  return s;
}

template <int D>
TraceSample trace_sample(double t, const double* y, const ControlOutputT<double, D>& out,
                         const ReferenceSampleT<D>& ref, const detail::LoopLayout& layout) {
  TraceSample sample = trace_sample<D>(t, robots_of_state(y, layout.robots), out, ref);
  sample.z_F = Eigen::Map<const Eigen::VectorXd>(y + layout.robot_states(), layout.q());
  sample.z_V =
      Eigen::Map<const Eigen::VectorXd>(y + layout.robot_states() + layout.q(), layout.q());
  return sample;
}

bool stop_requested(const SimulateOptions& o) {
  return o.stop && o.stop->load(std::memory_order_relaxed);
}

void load_initial(const Scenario& s, double* y) {
  for (std::size_t i = 0; i < s.initial.size(); ++i)
    for (int k = 0; k < 5; ++k) y[5 * i + static_cast<std::size_t>(k)] = s.initial[i](k);
}

template <int D>
void simulate_continuous(const Scenario& s, const SimulateOptions& opt, SimulationResult& result) {
  ClosedLoopT<D> loop(s);
  loop.stop_ = opt.stop;
  const detail::LoopLayout& layout = loop.layout();
  Cvodes cv(layout);
  load_initial(s, cv.y());
  cv.init(&cvodes_rhs<D>, &cvodes_quad<D>, &loop, s.simulation.rtol, s.simulation.atol);
  const double T = s.simulation.duration_s;

  // Trace rows are read from the dense output between steps: they never
  // change the steps (SimulateOptions::record_trace).
  std::vector<double> y_row(static_cast<std::size_t>(layout.loop_states()));
  auto record = [&](double t, const double* y) {
    typename ClosedLoopT<D>::Output out(layout.q());
    loop.observe(t, y, out);
    result.trace.push_back(trace_sample<D>(t, y, out, reference_sample<D>(s.reference, t), layout));
  };
  long next_trace = 0;
  const double dt_trace = opt.trace_interval_s;
  if (opt.record_trace) {
    record(0.0, cv.y());
    next_trace = 1;
  }

  detail::AbsoluteIntegralsT<D> absolute(layout.q());
  {
    const QVecT<double, D> e0 = formation_error_at<D>(s, 0.0, cv.y());
    absolute.start(0.0, e0.data(), cv.yQ() + layout.signed_error_integrals(),
                   cv.yQ() + layout.timed_signed_error_integrals());
  }
  // After every step: IAE and ITAE from the quadratures there, and the trace
  // rows inside the step.
  auto on_step = [&](double t_before, double t) {
    {
      const QVecT<double, D> e = formation_error_at<D>(s, t, cv.y());
      absolute.step(t, e.data(), cv.yQ() + layout.signed_error_integrals(),
                    cv.yQ() + layout.timed_signed_error_integrals());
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
  fill_final<D>(s, result, cv.y(), cv.yQ(), absolute, T);
}

// docs/model.md §5.2: controller step at t_k, plant advance to t_k+1 under
// the held command, repeat — the same two objects a co-simulation or a
// robot-side loop uses (sampled_controller.hpp, sampled_plant.hpp).
template <int D>
void simulate_sampled(const Scenario& s, const SimulateOptions& opt, SimulationResult& result) {
  SampledPlantOptions plant_options;
  plant_options.stop = opt.stop;
  plant_options.max_steps = opt.max_steps;
  SampledPlant plant(s, plant_options);
  const double T = s.simulation.duration_s;
  const double Ts = *s.simulation.sample_time_s;
  SampledControllerT<D> controller(cascade_config(s), Ts);
  const long N = std::lround(T / Ts);
  const int robot_count = static_cast<int>(s.initial.size());
  const detail::LoopLayout layout{robot_count};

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
  std::vector<RobotState> robots(static_cast<std::size_t>(robot_count));
  std::vector<double> y_k(static_cast<std::size_t>(layout.robot_states()));
  for (long k = 0; k < N; ++k) {
    const double t_k = k * Ts;
    const double t_next = (k == N - 1) ? T : (k + 1) * Ts;
    if (stop_requested(opt)) return fail_at(SimulationStatus::kInterrupted, t_k, "interrupted");

    plant.read_robots(robots);
    const ReferenceSampleT<D> ref = reference_sample<D>(s.reference, t_k);
    const auto& out = controller.step(t_k, robots, ref);
    if (!controller.ok())
      return fail_at(controller.status() == SampledControllerT<D>::Status::kDegenerateFormation
                         ? SimulationStatus::kDegenerateFormation
                         : SimulationStatus::kNonFinite,
                     t_k, controller.failure_reason());
    // docs/model.md §5.4: the robots' speeds and the command at the sample.
    for (int i = 0; i < robot_count; ++i)
      for (int c = 0; c < 5; ++c) y_k[static_cast<std::size_t>(5 * i + c)] = robots[i](c);
    if (!bounds.bounded(t_k, y_k.data(), out.U_ref))
      return fail_at(SimulationStatus::kDiverged, t_k, bounds.failure_reason_);
    if (opt.record_trace) {
      result.trace.push_back(trace_sample<D>(t_k, robots, out, ref));
      result.trace.back().z_F = controller.z_F();
      result.trace.back().z_V = controller.z_V();
    }

    // The plant delays the command by robot.delay itself (sampled_plant.hpp).
    plant.advance(std::span<const double>(out.U_ref.data(), out.U_ref.size()), t_next);
    if (plant.status() != SimulationStatus::kOk) {
      result.status = plant.status();
      result.failure_time_s = plant.failure_time_s();
      result.message = plant.message();
      finish_stats();
      return;
    }
  }
  finish_stats();
  plant.read_robots(robots);
  if (opt.record_trace) {
    // The command is evaluated at t_k only; the last row repeats the held one.
    ControlOutputT<double, D> last = controller.output();
    const Eigen::VectorXd q = formation_q_of(s, robots);
    last.q = q;
    result.trace.push_back(trace_sample<D>(T, robots, last, reference_sample<D>(s.reference, T)));
    result.trace.back().z_F = controller.z_F();
    result.trace.back().z_V = controller.z_V();
  }
  result.final_time_s = T;
  result.final_robots = robots;
  result.final_q = formation_q_of(s, robots);
  result.metrics = plant.metrics();
}

}  // namespace

std::vector<std::string> formation_variable_names(const Scenario& scenario) {
  if (scenario.reference.shape)
    return cluster_variable_names(static_cast<int>(scenario.initial.size()));
  return std::vector<std::string>(std::begin(kFormationNames), std::end(kFormationNames));
}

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
  os << "a trace of " << rows << " rows, more than the limit of " << kMaxTraceRows << " (about "
     << 250 + 136 * scenario.initial.size() << " bytes each in memory); choose a longer interval";
  return os.str();
}

SimulationResult simulate(const Scenario& scenario, const SimulateOptions& options) {
  if (const std::string problem = scenario.validate(); !problem.empty()) throw InputError(problem);
  if (const std::string problem = trace_size_problem(scenario, options); !problem.empty())
    throw InputError("trace: " + problem);
  SimulationResult result;
  result.controller = cascade_name(scenario.controller.kind);
  result.variables = formation_variable_names(scenario);
  result.sampled = scenario.simulation.sample_time_s.has_value();
  const bool triangle = !scenario.reference.shape;
  if (result.sampled)
    triangle ? simulate_sampled<kTriangle>(scenario, options, result)
             : simulate_sampled<kAnyFormation>(scenario, options, result);
  else
    triangle ? simulate_continuous<kTriangle>(scenario, options, result)
             : simulate_continuous<kAnyFormation>(scenario, options, result);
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
