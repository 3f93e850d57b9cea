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
#include <span>
#include <cmath>
#include <string>

#include "formtune/controllers/cascade.hpp"
#include "formtune/models/reference.hpp"
#include "formtune/models/robot.hpp"

namespace formtune {

/// The discrete state of the sampled cascade (docs/model.md §5.2) on a scalar
/// S: z_F,k-1, z_V,k-1, U_c,k-1, what saturation cut off the held command,
/// and the samples taken.
template <typename S, int D = kTriangle>
struct SampledLawState {
  SampledLawState() = default;
  explicit SampledLawState(int size)
      : z_F(zero_vector<QVecT<S, D>>(size)),
        z_V(zero_vector<QVecT<S, D>>(size)),
        U_c_previous(zero_vector<QVecT<S, D>>(size)),
        U_excess_previous(zero_vector<QVecT<double, D>>(size)) {}
  QVecT<S, D> z_F = zero_vector<QVecT<S, D>>(D);
  QVecT<S, D> z_V = zero_vector<QVecT<S, D>>(D);
  QVecT<S, D> U_c_previous = zero_vector<QVecT<S, D>>(D);
  QVecT<double, D> U_excess_previous = zero_vector<QVecT<double, D>>(D);
  long samples = 0;
};

/// One sample k of the discrete cascade above on any scalar S, with the gains
/// g (Gains, or GainsT<S> for the exact gradient): the one implementation
/// behind SampledController::step. Updates `state` and fills `out`; returns
/// false on a degenerate formation (out.degeneracy says which; z_F is
/// updated from out.q_error all the same, the rest of the state is not).
template <typename S, typename GainSet, int D>
bool sampled_law_step(const CascadeController& cascade, const GainSet& g, double Ts,
                      const FormationStateT<S, D>& x, const ReferenceSampleT<D>& ref,
                      SampledLawState<S, D>& state, ControlOutputT<S, D>& out) {
  using Vec = QVecT<S, D>;
  const int n = static_cast<int>(x.h.size());
  // Anti-windup (docs/model.md §1.4) decides on the command held since the
  // last sample: while it is clamped, the integrators it names take no step.
  const bool hold_z_F = cascade.holds_z_F(state.U_excess_previous);
  // The outer law reads z_F,k = z_F,k-1 + Ts e_k, formed from the e_k it
  // computes (held: z_F,k = z_F,k-1).
  Vec y;
  if constexpr (D == kAnyFormation) y.resize(n);
  const Vec q_d = ref.q_d.template cast<S>(), qdot_d = ref.qdot_d.template cast<S>();
  out.degeneracy = FormationDegeneracy::kNone;
  if (cascade.outer_law(g, x.h, state.z_F, q_d, qdot_d, out.q, out.q_error, y, out.degeneracy,
                        CascadeController::SampledIntegral{hold_z_F ? 0.0 : Ts})) {
    bool finite = true;
    for (int k = 0; k < n; ++k) finite = finite && std::isfinite(scalar_value(y(k)));
    if (!finite)
      out.degeneracy = FormationDegeneracy::kSingularJacobian;
    else
      out.U_c = robot_velocities_from_points<S>(x.psi, y, cascade.config().a_m);
  }
  if (!hold_z_F) state.z_F += Ts * out.q_error;
  out.z_F_held = hold_z_F;
  if (out.degeneracy != FormationDegeneracy::kNone) return false;
  out.Udot_c = state.samples == 0 ? zero_vector<Vec>(n) : Vec((out.U_c - state.U_c_previous) / Ts);
  state.U_c_previous = out.U_c;
  if (!cascade.config().anti_windup) {
    state.z_V += Ts * (out.U_c - x.U);  // z_V,k = z_V,k-1 + Ts (U_c,k - U_r,k)
  } else {
    for (int k = 0; k < n; ++k) {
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

/// The sampled cascade of one formation: SampledController for the
/// triangle, SampledControllerN for the virtual structure of N robots
/// (CascadeConfig::robots of them).
template <int D = kTriangle>
class SampledControllerT {
 public:
  using Output = ControlOutputT<double, D>;
  using Vec = QVecT<double, D>;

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
  /// range (CascadeController), the configuration's formation is not this
  /// class's (the triangle's for SampledController), or sample_time_s is not
  /// a finite number > 0.
  SampledControllerT(const CascadeConfig& config, double sample_time_s);

  /// Back to before the first sample: z_F = z_V = 0, no previous U_c (the
  /// next step is k = 0 again, with Udot_c = 0), status ok.
  void reset();

  /// One sample at t_k from the measured states [x y psi u w] of robots 1 …
  /// N and the reference at t_k (evaluate_reference(spec, t_k) of
  /// models/reference.hpp). Returns output(): U_ref is the command to hold
  /// until t_k + Ts; q, q_error, U_c, Udot_c are the intermediate values.
  /// Throws InputError if the robots are not the configuration's number.
  ///
  /// Check ok() after every step. A failed step (status() != kOk) sets U_ref
  /// to zero (every robot commanded to stop) and latches: further steps
  /// return the zero command with the same status until reset().
  const Output& step(double t_k_s, std::span<const RobotState> robots,
                     const ReferenceSampleT<D>& ref);
  /// The same from positions h, headings psi and velocities U.
  const Output& step(double t_k_s, const FormationStateT<double, D>& x,
                     const ReferenceSampleT<D>& ref);

  Status status() const { return status_; }
  bool ok() const { return status_ == Status::kOk; }
  /// Empty when ok; else "degenerate formation: <docs/model.md §2.5 message>"
  /// or "non-finite command" (builds a string: call it only on failure).
  std::string failure_reason() const;

  const Output& output() const { return out_; }
  const Vec& z_F() const { return state_.z_F; }
  const Vec& z_V() const { return state_.z_V; }
  /// Samples taken since construction or reset() (the next step's k).
  long samples() const { return state_.samples; }
  /// t_k of the last step (0 before the first).
  double last_time_s() const { return last_time_s_; }
  double sample_time_s() const { return sample_time_s_; }
  int robots() const { return cascade_.config().robots; }
  const CascadeController& cascade() const { return cascade_; }
  const CascadeConfig& config() const { return cascade_.config(); }

 private:
  CascadeController cascade_;
  double sample_time_s_;
  SampledLawState<double, D> state_;
  double last_time_s_ = 0.0;
  Status status_ = Status::kOk;
  Output out_;
  FormationStateT<double, D> x_;  ///< step's measured state (sized once)
};
using SampledController = SampledControllerT<kTriangle>;
using SampledControllerN = SampledControllerT<kAnyFormation>;
extern template class SampledControllerT<kTriangle>;
extern template class SampledControllerT<kAnyFormation>;

/// [x y psi u w] of the robots as the controller's FormationState (three
/// robots for D = kTriangle, any number up to kMaxRobots otherwise). Throws
/// InputError if the triangle is not given three.
template <int D = kTriangle>
FormationStateT<double, D> formation_state(std::span<const RobotState> robots);
extern template FormationStateT<double, kTriangle> formation_state<kTriangle>(
    std::span<const RobotState>);
extern template FormationStateT<double, kAnyFormation> formation_state<kAnyFormation>(
    std::span<const RobotState>);

}  // namespace formtune
