#include "formtune/simulation/sensitivity.hpp"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "formtune/controllers/sampled_controller.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/simulation/detail/continuous_control_ad.ipp"
#include "formtune/simulation/detail/continuous_segments.hpp"
#include "formtune/simulation/detail/cvodes_problem.hpp"
#include "formtune/simulation/detail/plant_between_samples.hpp"

namespace formtune {

namespace {

using detail::ClosedLoop;
using detail::kLoopStates;
using detail::kRobotStates;

/// Directions per pass: the gains are Jets of this many directions, and P
/// parameters take ceil(P / kDirections) passes of the right-hand side
/// (one instantiation of the nested laws; 4 covers the shipped examples in
/// one pass).
constexpr int kDirections = 4;
using Dual = ceres::Jet<double, kDirections>;

/// The metrics that enter the tuning cost: ISE (6) and effort (1).
constexpr int kCostQuadratures = 7;
static_assert(kLoopStates == detail::kFixedDenseSize,
              "the Newton systems are the loop's 27 states");

/// The gains on Dual, with direction d = 1 on the components that parameter
/// first + d moves.
GainsT<Dual> seeded_gains(const Gains& gains, const std::vector<GainParameter>& parameters,
                          int first) {
  GainsT<Dual> g;
  for_each_gain(g, [&](const GainInfo& info, auto& dst) {
    const double* v = gain_by_name(gains, info.name);
    for (int k = 0; k < dst.size(); ++k) dst(k) = Dual(v[k]);
    for (int d = 0; d < kDirections; ++d) {
      const int p = first + d;
      if (p >= static_cast<int>(parameters.size()) || parameters[p].gain != info.name) continue;
      for (int k = 0; k < dst.size(); ++k)
        if (parameters[p].component < 0 || parameters[p].component == k) dst(k).v(d) = 1.0;
    }
  });
  g.switch_function = gains.switch_function;
  return g;
}

int passes(int n_parameters) { return (n_parameters + kDirections - 1) / kDirections; }

void fail(SimulationResult& r, SimulationStatus status, double t, const std::string& reason) {
  r.status = status;
  r.failure_time_s = t;
  r.message = detail::failure_message(status, t, reason);
}

// ---------------------------------------------------------------------------
// Continuous mode: CVODES forward sensitivities.

/// The closed loop of simulator.cpp (its double right-hand side records
/// failures) plus the same loop on Dual for the sensitivity equations.
struct SensitivityLoop {
  explicit SensitivityLoop(const Scenario& s, const std::vector<GainParameter>& params)
      : loop(s), parameters(params) {
    for (int c = 0; c < passes(static_cast<int>(params.size())); ++c)
      gains.push_back(seeded_gains(s.controller.gains, params, c * kDirections));
  }

  /// ydot and the cost quadratures' integrands on Dual at (t, y); false on
  /// a degenerate formation.
  bool rhs(double t, const Dual* y, const GainsT<Dual>& g, Dual* ydot, Dual* yQdot) const {
    const FormationStateT<Dual> x = detail::unpack_robots(y);
    Vec6T<Dual> z_F, z_V;
    for (int j = 0; j < 6; ++j) {
      z_F(j) = y[kRobotStates + j];
      z_V(j) = y[kRobotStates + 6 + j];
    }
    ControlOutputT<Dual> out;
    detail::step_continuous_t(loop.controller_, g, x, z_F, z_V,
                              evaluate_reference(loop.scenario_.reference, t), out);
    if (out.degeneracy != FormationDegeneracy::kNone) return false;
    if (ydot) {
      detail::plant_derivative_after_step(loop.phi_plant_, y, out, ydot);
      for (int j = 0; j < 6; ++j) {
        const Dual p_error = out.U_c(j) - x.U(j);
        // The rates of simulator.cpp, held by anti-windup on the values (docs/model.md §1.4).
        ydot[kRobotStates + j] = out.z_F_held ? Dual(0.0) : out.q_error(j);
        ydot[kRobotStates + 6 + j] =
            loop.controller_.holds_z_V(out.U_excess, j, scalar_value(p_error)) ? Dual(0.0)
                                                                               : p_error;
      }
    }
    if (yQdot) {
      for (int j = 0; j < 6; ++j) yQdot[j] = out.q_error(j) * out.q_error(j);
      Dual effort = out.U_ref(0) * out.U_ref(0);
      for (int k = 1; k < 6; ++k) effort += out.U_ref(k) * out.U_ref(k);
      yQdot[6] = effort;
    }
    return true;
  }

  /// Seeds y on Dual: value y, direction d the sensitivity of parameter first + d.
  void seed(const double* y, N_Vector* yS, int first, int n, Dual* out) const {
    const int P = static_cast<int>(parameters.size());
    for (int k = 0; k < n; ++k) {
      out[k] = Dual(y[k]);
      for (int d = 0; d < kDirections && first + d < P; ++d)
        out[k].v(d) = N_VGetArrayPointer(yS[first + d])[k];
    }
  }

  ClosedLoop loop;
  std::vector<GainParameter> parameters;
  std::vector<GainsT<Dual>> gains;  ///< one per pass
};

// The CVODES callbacks: an exception waits in the problem's guard
// (cvodes_problem.hpp) and is rethrown once CVode has returned.
int f_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
  return detail::cvodes_callback<SensitivityLoop>(user, [&](SensitivityLoop& s) {
    return s.loop.continuous_rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)) ? 0 : -1;
  });
}

int f_quad(sunrealtype t, N_Vector y, N_Vector yQdot, void* user) {
  return detail::cvodes_callback<SensitivityLoop>(user, [&](SensitivityLoop& s) {
    ControlOutput out;
    if (!s.loop.control_continuous(t, N_VGetArrayPointer(y), out)) return -1;
    double* q = N_VGetArrayPointer(yQdot);
    for (int j = 0; j < 6; ++j) q[j] = out.q_error(j) * out.q_error(j);
    q[6] = out.U_ref.squaredNorm();
    return s.loop.finite_or_fail(t, q, kCostQuadratures, "metric integrand") ? 0 : -1;
  });
}

int f_sens(int Ns, sunrealtype t, N_Vector y, N_Vector /*ydot*/, N_Vector* yS, N_Vector* ySdot,
           void* user, N_Vector, N_Vector) {
  return detail::cvodes_callback<SensitivityLoop>(user, [&](SensitivityLoop& s) {
    const double* yv = N_VGetArrayPointer(y);
    std::array<Dual, kLoopStates> yd, dd;
    for (int c = 0; c * kDirections < Ns; ++c) {
      const int first = c * kDirections;
      s.seed(yv, yS, first, kLoopStates, yd.data());
      if (!s.rhs(t, yd.data(), s.gains[c], dd.data(), nullptr)) return -1;
      for (int d = 0; d < kDirections && first + d < Ns; ++d) {
        double* out = N_VGetArrayPointer(ySdot[first + d]);
        for (int k = 0; k < kLoopStates; ++k) out[k] = dd[k].v(d);
        for (int k = 0; k < kLoopStates; ++k)
          if (!std::isfinite(out[k])) return -1;
      }
    }
    return 0;
  });
}

int f_quad_sens(int Ns, sunrealtype t, N_Vector y, N_Vector* yS, N_Vector /*yQdot*/,
                N_Vector* yQSdot, void* user, N_Vector, N_Vector) {
  return detail::cvodes_callback<SensitivityLoop>(user, [&](SensitivityLoop& s) {
    const double* yv = N_VGetArrayPointer(y);
    std::array<Dual, kLoopStates> yd;
    std::array<Dual, kCostQuadratures> qd;
    for (int c = 0; c * kDirections < Ns; ++c) {
      const int first = c * kDirections;
      s.seed(yv, yS, first, kLoopStates, yd.data());
      if (!s.rhs(t, yd.data(), s.gains[c], nullptr, qd.data())) return -1;
      for (int d = 0; d < kDirections && first + d < Ns; ++d) {
        double* out = N_VGetArrayPointer(yQSdot[first + d]);
        for (int k = 0; k < kCostQuadratures; ++k) out[k] = qd[k].v(d);
      }
    }
    return 0;
  });
}

/// The loop's CVODES problem (cvodes_problem.hpp, as in simulator.cpp) with
/// forward sensitivities of the state and the cost quadratures.
class SensitivityCvodes : public detail::CvodesProblem {
 public:
  explicit SensitivityCvodes(int n_sens)
      : CvodesProblem(kLoopStates, kCostQuadratures),
        ns_(n_sens),
        yS_(N_VCloneVectorArray(ns_, y_vector()), ns_),
        yQS_(N_VCloneVectorArray(ns_, yQ_vector()), ns_) {
    if (!yS_.v || !yQS_.v) throw RunFailure("CVODES: out of memory");
    for (int i = 0; i < ns_; ++i) {
      N_VConst(0.0, yS_.v[i]);  // the initial state does not depend on the gains
      N_VConst(0.0, yQS_.v[i]);
    }
  }
  SensitivityCvodes(const SensitivityCvodes&) = delete;
  SensitivityCvodes& operator=(const SensitivityCvodes&) = delete;

  void init(void* user, double rtol, double atol, std::vector<double> pbar) {
    CvodesProblem::init(&f_rhs, &f_quad, user, rtol, atol);
    void* mem = memory();
    // Forward sensitivities with the AD right-hand side, staggered (the
    // state's Newton iteration converges first, then the sensitivities'
    // linear corrector reuses its matrix), error control on the
    // sensitivities too, with the tolerances CVODES estimates from the
    // state's scaled by the parameters' magnitudes pbar.
    check(CVodeSensInit(mem, ns_, CV_STAGGERED, &f_sens, yS_.v), "CVodeSensInit");
    check(CVodeSetSensParams(mem, nullptr, pbar.data(), nullptr), "CVodeSetSensParams");
    check(CVodeSensEEtolerances(mem), "CVodeSensEEtolerances");
    check(CVodeSetSensErrCon(mem, SUNTRUE), "CVodeSetSensErrCon");
    check(CVodeQuadSensInit(mem, &f_quad_sens, yQS_.v), "CVodeQuadSensInit");
    check(CVodeQuadSensEEtolerances(mem), "CVodeQuadSensEEtolerances");
    check(CVodeSetQuadSensErrCon(mem, SUNTRUE), "CVodeSetQuadSensErrCon");
  }

  /// One internal step toward t_stop (CV_ONE_STEP: the steps of one
  /// CV_NORMAL call to t_stop, continuous_segments.hpp); at t_stop the
  /// quadratures and the sensitivities are read back, for the restart there
  /// or the result.
  int step(double t_stop, double& t_reached) {
    const int flag = solve(t_stop, t_reached, CV_ONE_STEP);
    if (flag == CV_TSTOP_RETURN) {
      sunrealtype t = 0.0;
      check(CVodeGetQuad(memory(), &t, yQ_vector()), "CVodeGetQuad");
      check(CVodeGetSens(memory(), &t, yS_.v), "CVodeGetSens");
      check(CVodeGetQuadSens(memory(), &t, yQS_.v), "CVodeGetQuadSens");
    }
    return flag;
  }

  /// Restart at t with the current state, quadratures and sensitivities.
  void restart(double t) {
    CvodesProblem::restart(t);
    check(CVodeSensReInit(memory(), CV_STAGGERED, yS_.v), "CVodeSensReInit");
    check(CVodeQuadSensReInit(memory(), yQS_.v), "CVodeQuadSensReInit");
  }

  const double* yS(int i) const { return N_VGetArrayPointer(yS_.v[i]); }
  const double* yQS(int i) const { return N_VGetArrayPointer(yQS_.v[i]); }

 private:
  /// An array of N_Vectors owned from its allocation on, so that a throw in
  /// the constructor frees the arrays made before it. The initial and
  /// read-back arrays only: CVODES works on its own clones.
  struct VectorArray {
    VectorArray(N_Vector* vectors, int count) : v(vectors), n(count) {}
    ~VectorArray() {
      if (v) N_VDestroyVectorArray(v, n);
    }
    VectorArray(const VectorArray&) = delete;
    VectorArray& operator=(const VectorArray&) = delete;
    N_Vector* v;
    int n;
  };
  int ns_;
  VectorArray yS_;
  VectorArray yQS_;
};

/// The magnitude of each parameter (CVODES scales the sensitivities'
/// tolerances by it).
std::vector<double> parameter_scales(const Gains& gains, const std::vector<GainParameter>& params) {
  std::vector<double> pbar;
  for (const GainParameter& p : params) {
    const double* v = gain_by_name(gains, p.gain);
    const int size =
        gain_info(p.gain)->size_for(gains.formation_size());  // validated by the caller
    double scale = 0.0;
    for (int k = 0; k < size; ++k)
      if (p.component < 0 || p.component == k) scale = std::max(scale, std::abs(v[k]));
    pbar.push_back(scale > 0.0 ? scale : 1.0);
  }
  return pbar;
}

/// The continuous pass: the simulator's segments (continuous_segments.hpp)
/// with the forward sensitivities of the state and the cost quadratures.
void sensitivities_continuous(const Scenario& s, const std::vector<GainParameter>& params,
                              const SimulateOptions& opt, MetricSensitivities& m) {
  const int P = static_cast<int>(params.size());
  SensitivityLoop sl(s, params);
  sl.loop.stop_ = opt.stop;
  SimulationResult& r = m.run;
  SensitivityCvodes cv(P);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 5; ++k) cv.y()[5 * i + k] = s.initial[i](k);
  cv.init(&sl, s.simulation.rtol, s.simulation.atol, parameter_scales(s.controller.gains, params));
  if (!detail::integrate_segments(cv, sl.loop, s, opt, r, [](double, double) {})) return;
  r.final_time_s = s.simulation.duration_s;
  for (int j = 0; j < 6; ++j) r.metrics.ise(j) = cv.yQ()[j];
  r.metrics.effort = cv.yQ()[6];
  for (int i = 0; i < P; ++i) {
    for (int j = 0; j < 6; ++j) m.ise(j, i) = cv.yQS(i)[j];
    m.effort(i) = cv.yQS(i)[6];
  }
}

// ---------------------------------------------------------------------------
// Sampled mode: forward-mode AD through the sampled simulation.

/// One pass (kDirections parameters from `first`) of the sampled loop of
/// simulator.cpp on Dual: its controller step (sampled_law_step, which
/// SampledController runs) and its plant (PlantBetweenSamples, which
/// SampledPlant runs), with the simulator's checks at each sample (docs/model.md
/// §5.4); fills the result's columns of those parameters.
void sampled_pass(const Scenario& s, const std::vector<GainParameter>& params, int first,
                  const SimulateOptions& opt, MetricSensitivities& m) {
  SimulationResult& r = m.run;
  const CascadeController cascade(cascade_config(s));
  const GainsT<Dual> g = seeded_gains(s.controller.gains, params, first);
  const double T = s.simulation.duration_s;
  const double Ts = *s.simulation.sample_time_s;
  const long N = std::lround(T / Ts);
  SampledLawState<Dual> state;
  detail::PlantBetweenSamples<Dual> plant(s, opt.stop, opt.max_steps);
  detail::RhsFailure bounds;  // the divergence bounds at the samples
  bounds.set_bounds(s.simulation);
  for (long k = 0; k < N; ++k) {
    const double t_k = k * Ts;
    const double t_next = (k == N - 1) ? T : (k + 1) * Ts;
    if (opt.stop && opt.stop->load(std::memory_order_relaxed))
      return fail(r, SimulationStatus::kInterrupted, t_k, "interrupted");
    const Dual* y = plant.y().data();
    ControlOutputT<Dual> out;
    if (!sampled_law_step(cascade, g, Ts, detail::unpack_robots(y),
                          evaluate_reference(s.reference, t_k), state, out))
      return fail(r, SimulationStatus::kDegenerateFormation, t_k,
                  std::string("degenerate formation: ") + describe(out.degeneracy));
    if (!detail::all_values_finite(out.U_ref))
      return fail(r, SimulationStatus::kNonFinite, t_k, "non-finite command");
    if (!bounds.bounded(t_k, y, out.U_ref))
      return fail(r, SimulationStatus::kDiverged, t_k, bounds.failure_reason_);
    if (plant.advance(out.U_ref, t_next) != SimulationStatus::kOk) {
      r.status = plant.status();
      r.failure_time_s = plant.failure_time_s();
      r.message = plant.message();
      return;
    }
  }
  r.steps = plant.steps();
  r.rhs_evaluations = plant.rhs_evaluations();
  r.restarts = plant.restarts();
  r.final_time_s = T;
  r.metrics = plant.metrics();
  const int P = static_cast<int>(params.size());
  const Dual* yQ = plant.y().data() + kRobotStates;
  for (int d = 0; d < kDirections && first + d < P; ++d) {
    for (int j = 0; j < 6; ++j) m.ise(j, first + d) = yQ[j].v(d);
    m.effort(first + d) = yQ[detail::kEffortIntegral].v(d);
  }
}

}  // namespace

std::string sensitivity_problem(const Scenario& s) {
  if (s.reference.shape) return kShapeNotTunable;
  if (s.controller.kind.inner == InnerLaw::kSmcv) {
    const SwitchFunction f = s.controller.gains.switch_function;
    if (f == SwitchFunction::kSign)
      return "controller.gains.switch: sign jumps at s = 0, so the cost has no gradient (use "
             "sigmoid or tanh)";
    if (f == SwitchFunction::kSat)
      return "controller.gains.switch: sat has kinks at |s| = switch_width, so the cost is not "
             "differentiable there (use sigmoid or tanh)";
  }
  if (s.controller.anti_windup && !s.simulation.sample_time_s)
    return "controller.anti_windup: in continuous mode conditional integration switches the "
           "integrators' rates on and off, so the cost has kinks there (sampled mode decides at "
           "the samples and is differentiable)";
  if (s.robot.delay_s > 0.0)
    return "robot.delay: the gradient does not follow a command delay (sampled mode with "
           "robot.delay > 0)";
  return {};
}

MetricSensitivities simulate_sensitivities(const Scenario& scenario,
                                           const std::vector<GainParameter>& parameters,
                                           const SimulateOptions& options) {
  if (const std::string problem = scenario.validate(); !problem.empty()) throw InputError(problem);
  if (const std::string problem = sensitivity_problem(scenario); !problem.empty())
    throw InputError(problem);
  // CVODES has no sensitivity system of size 0 (its clone would fail as "out
  // of memory"): say what is wrong instead.
  if (parameters.empty()) throw InputError("gradient: expected at least one gain to differentiate");
  for (const GainParameter& p : parameters) {
    const GainInfo* info = gain_info(p.gain);
    if (!info) throw InputError("gradient: '" + p.gain + "' is not a numeric gain");
    const int size = info->size_for(scenario.controller.gains.formation_size());
    if (p.component < -1 || p.component >= size)
      throw InputError("gradient: " + p.gain + " has no component " + std::to_string(p.component));
  }
  const int P = static_cast<int>(parameters.size());
  MetricSensitivities m;
  m.ise = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, P);
  m.effort = Eigen::VectorXd::Zero(P);
  m.run.controller = cascade_name(scenario.controller.kind);
  m.run.sampled = scenario.simulation.sample_time_s.has_value();
  if (m.run.sampled) {
    // One pass per kDirections parameters (at least one: the values).
    for (int first = 0; first < std::max(P, 1); first += kDirections) {
      sampled_pass(scenario, parameters, first, options, m);
      if (!m.run.ok()) break;
    }
  } else {
    sensitivities_continuous(scenario, parameters, options, m);
  }
  detail::add_start_hint(scenario, m.run);
  if (!m.run.ok()) {
    m.ise.setZero();
    m.effort.setZero();
  } else if (!m.ise.allFinite() || !m.effort.allFinite() || !m.run.metrics.ise.allFinite()) {
    fail(m.run, SimulationStatus::kNonFinite, scenario.simulation.duration_s,
         "non-finite metric or derivative");
    m.ise.setZero();
    m.effort.setZero();
  }
  return m;
}

}  // namespace formtune
