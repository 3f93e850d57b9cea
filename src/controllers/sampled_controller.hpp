// The discrete cascade of the sampled mode (docs/model.md §5.2), as a robot
// runs it: call step() once per sample t_k = k Ts with the measured robot
// states and the reference at t_k, send the returned U_ref to the robots and
// hold it until the next sample.
//
//   e_k      = q_d(t_k) - q(h(t_k))           (theta wrapped)
//   z_F,k    = z_F,k-1 + Ts e_k               (z_F,-1 = 0)
//   U_c,k    = outer law, eqs. (5) or (6)–(8), with z_F,k
//   Udot_c,k = (U_c,k - U_c,k-1) / Ts,        Udot_c,0 = 0
//   z_V,k    = z_V,k-1 + Ts (U_c,k - U_r,k)   (z_V,-1 = 0)
//   U_ref,k  = inner law, eqs. (9)–(17), then saturation (docs/model.md §1.4)
//
// With anti_windup, a z_F,k or z_V,k step is skipped while the command held
// since t_k-1 is clamped (CascadeController::holds_z_F, holds_z_V).
//
// This is exactly what `formtune simulate` runs in sampled mode (one
// implementation). The header needs Eigen only, the step allocates nothing.
// One object per formation; it is not thread-safe (it owns the discrete
// state), but independent objects are.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "formtune/controllers/cascade.hpp"
#include "formtune/models/reference.hpp"
#include "formtune/models/robot.hpp"

namespace formtune {

/// The discrete state of the sampled cascade (docs/model.md §5.2) on a scalar
/// S: z_F,k-1, z_V,k-1, U_c,k-1, what saturation cut off the held command,
/// and the samples taken.
template <typename S>
struct SampledLawState {
  Vec6T<S> z_F = Vec6T<S>::Zero();
  Vec6T<S> z_V = Vec6T<S>::Zero();
  Vec6T<S> U_c_previous = Vec6T<S>::Zero();
  Vec6 U_excess_previous = Vec6::Zero();
  long samples = 0;
};

/// One sample k of the discrete cascade above on any scalar S, with the gains
/// g (Gains, or GainsT<S> for the exact gradient): the one implementation
/// behind SampledController::step. Updates `state` and fills `out`; returns
/// false on a degenerate formation (out.degeneracy says which; z_F is
/// updated from out.q_error all the same, the rest of the state is not).
template <typename S, typename GainSet>
bool sampled_law_step(const CascadeController& cascade, const GainSet& g, double Ts,
                      const FormationStateT<S>& x, const ReferenceSample& ref,
                      SampledLawState<S>& state, ControlOutputT<S>& out) {
  // Anti-windup (docs/model.md §1.4) decides on the command held since the
  // last sample: while it is clamped, the integrators it names take no step.
  const bool hold_z_F = cascade.holds_z_F(state.U_excess_previous);
  // The outer law reads z_F,k = z_F,k-1 + Ts e_k, formed from the e_k it
  // computes (held: z_F,k = z_F,k-1).
  Vec6T<S> y;
  const Vec6T<S> q_d = ref.q_d.template cast<S>(), qdot_d = ref.qdot_d.template cast<S>();
  out.degeneracy = FormationDegeneracy::kNone;
  if (cascade.outer_law(g, x.h, state.z_F, q_d, qdot_d, out.q, out.q_error, y, out.degeneracy,
                        CascadeController::SampledIntegral{hold_z_F ? 0.0 : Ts})) {
    bool finite = true;
    for (int k = 0; k < 6; ++k) finite = finite && std::isfinite(scalar_value(y(k)));
    if (!finite)
      out.degeneracy = FormationDegeneracy::kSingularJacobian;
    else
      out.U_c = robot_velocities_from_points<S>(x.psi, y, cascade.config().a_m);
  }
  if (!hold_z_F) state.z_F += Ts * out.q_error;
  out.z_F_held = hold_z_F;
  if (out.degeneracy != FormationDegeneracy::kNone) return false;
  out.Udot_c = state.samples == 0 ? Vec6T<S>(Vec6T<S>::Zero())
                                  : Vec6T<S>((out.U_c - state.U_c_previous) / Ts);
  state.U_c_previous = out.U_c;
  if (!cascade.config().anti_windup) {
    state.z_V += Ts * (out.U_c - x.U);  // z_V,k = z_V,k-1 + Ts (U_c,k - U_r,k)
  } else {
    for (int k = 0; k < 6; ++k) {
      const S p_error = out.U_c(k) - x.U(k);
      if (!cascade.holds_z_V(state.U_excess_previous, k, scalar_value(p_error)))
        state.z_V(k) += Ts * p_error;
    }
  }
  out.U_ref = cascade.inner_law<S>(g, out.U_c, out.Udot_c, x.U, state.z_V, &out.U_excess);
  state.U_excess_previous = out.U_excess;
  ++state.samples;
  return true;
}

class SampledController {
 public:
  enum class Status {
    kOk,
    /// A condition of docs/model.md §2.5 held at the last sample (robots
    /// coincident or collinear, robot 1 at the centroid, or a numerically
    /// singular solve): output().degeneracy says which.
    kDegenerateFormation,
    /// The inner law produced a non-finite command (e.g. non-finite measurements).
    kNonFiniteCommand,
  };

  /// Throws InputError if a gain, a, phi_model or the saturation is out of
  /// range (CascadeController) or sample_time_s is not a finite number > 0.
  SampledController(const CascadeConfig& config, double sample_time_s);

  /// Back to before the first sample: z_F = z_V = 0, no previous U_c (the
  /// next step is k = 0 again, with Udot_c = 0), status ok.
  void reset();

  /// One sample at t_k from the measured states [x y psi u w] of robots 1, 2,
  /// 3 and the reference at t_k (evaluate_reference(spec, t_k) of
  /// models/reference.hpp). Returns output(): U_ref is the command to hold
  /// until t_k + Ts; q, q_error, U_c, Udot_c are the intermediate values.
  ///
  /// Check ok() after every step. A failed step (status() != kOk) sets U_ref
  /// to zero (every robot commanded to stop) and latches: further steps
  /// return the zero command with the same status until reset().
  const ControlOutput& step(double t_k_s, const std::array<RobotState, 3>& robots,
                            const ReferenceSample& ref);
  /// The same from positions h, headings psi and velocities U.
  const ControlOutput& step(double t_k_s, const FormationState& x, const ReferenceSample& ref);

  Status status() const { return status_; }
  bool ok() const { return status_ == Status::kOk; }
  /// Empty when ok; else "degenerate formation: <docs/model.md §2.5 message>"
  /// or "non-finite command" (builds a string: call it only on failure).
  std::string failure_reason() const;

  const ControlOutput& output() const { return out_; }
  const Vec6& z_F() const { return state_.z_F; }
  const Vec6& z_V() const { return state_.z_V; }
  /// Samples taken since construction or reset() (the next step's k).
  long samples() const { return state_.samples; }
  /// t_k of the last step (0 before the first).
  double last_time_s() const { return last_time_s_; }
  double sample_time_s() const { return sample_time_s_; }
  const CascadeController& cascade() const { return cascade_; }
  const CascadeConfig& config() const { return cascade_.config(); }

 private:
  CascadeController cascade_;
  double sample_time_s_;
  SampledLawState<double> state_;
  double last_time_s_ = 0.0;
  Status status_ = Status::kOk;
  ControlOutput out_;
};

/// [x y psi u w] of three robots as the controller's FormationState.
FormationState formation_state(const std::array<RobotState, 3>& robots);

}  // namespace formtune
