// The cascaded formation controller (docs/model.md §4): outer formation law → inner
// dynamic compensation, one law configured by a CascadeKind and Gains.
//
// The controller is a const description (gains, a, phi_model); the integral
// states z_F, z_V are passed in by the caller (the continuous-mode simulator
// keeps them in its ODE state, SampledController in its discrete state), so
// one object serves any number of concurrent simulations and the step
// allocates nothing.
//
// Eigen only: a robot's own code links formtune::controllers without Ceres.
// The outer law is a template on the scalar type; the continuous mode's AD
// instantiation (a ceres::Jet) lives in the simulation layer
// (formtune/simulation/continuous_control.hpp).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <type_traits>
#include <utility>

#include "formtune/controllers/gains.hpp"
#include "formtune/controllers/vector_math.hpp"
#include "formtune/models/formation.hpp"
#include "formtune/models/reference.hpp"
#include "formtune/models/robot.hpp"
#include "formtune/models/virtual_structure.hpp"

namespace formtune {

template <typename T>
using Vec3T = Eigen::Matrix<T, 3, 1>;
using Vec3 = Vec3T<double>;

/// Positions h and headings psi of the robots, and their velocities U, on a
/// scalar S (double; a ceres::Jet carrying derivatives with respect to gains
/// for the exact gradient of the tuning cost), for the formation size D
/// (kTriangle: three robots; kAnyFormation: N robots, sized at construction).
template <typename S, int D = kTriangle>
struct FormationStateT {
  FormationStateT() = default;
  explicit FormationStateT(int robots)
      : h(zero_vector<QVecT<S, D>>(2 * robots)),
        psi(zero_vector<RobotVecT<S, D>>(robots)),
        U(zero_vector<QVecT<S, D>>(2 * robots)) {}
  int robots() const { return static_cast<int>(psi.size()); }

  QVecT<S, D> h = zero_vector<QVecT<S, D>>(D);                ///< [x1 y1 … xN yN] [m]
  RobotVecT<S, D> psi = zero_vector<RobotVecT<S, D>>(D / 2);  ///< headings [rad]
  QVecT<S, D> U = zero_vector<QVecT<S, D>>(D);  ///< [u1 w1 … uN wN] measured velocities
};
using FormationState = FormationStateT<double>;
/// The same for N robots (the virtual structure).
using FormationStateN = FormationStateT<double, kAnyFormation>;

/// Optional command saturation |u_ref| <= u_max, |w_ref| <= w_max (docs/model.md §1).
struct Saturation {
  double u_max = 0.0;  ///< [m/s]
  double w_max = 0.0;  ///< [rad/s]
};

/// What one evaluation of the cascade produces (on the scalar S of its
/// inputs), for the formation size D (sized at construction when dynamic).
template <typename S, int D = kTriangle>
struct ControlOutputT {
  using Vec = QVecT<S, D>;
  ControlOutputT() = default;
  explicit ControlOutputT(int size)
      : q(zero_vector<Vec>(size)),
        q_error(zero_vector<Vec>(size)),
        U_c(zero_vector<Vec>(size)),
        Udot_c(zero_vector<Vec>(size)),
        U_ref(zero_vector<Vec>(size)),
        h_dot(zero_vector<Vec>(size)),
        U_excess(zero_vector<QVecT<double, D>>(size)) {}

  Vec q = zero_vector<Vec>(D);        ///< formation variables
  Vec q_error = zero_vector<Vec>(D);  ///< q~ = q_d - q, theta wrapped to (-pi, pi]
  Vec U_c = zero_vector<Vec>(D);      ///< outer-law command
  Vec Udot_c = zero_vector<Vec>(D);   ///< its time derivative (AD in continuous mode)
  Vec U_ref = zero_vector<Vec>(D);    ///< command sent to the robots (after saturation)
  /// hdot = J_R(psi) U_r, the points' velocities at the evaluated state
  /// (continuous mode only, where the outer law's derivative needs them; the
  /// simulator takes the plant's kinematics from them). Zero otherwise.
  Vec h_dot = zero_vector<Vec>(D);
  /// The inner law's command minus U_ref: what saturation cut off (> 0 above
  /// the limit, < 0 below it, 0 where the command was not clamped).
  QVecT<double, D> U_excess = zero_vector<QVecT<double, D>>(D);
  /// Anti-windup held z_F at this evaluation (continuous mode: zdot_F = 0,
  /// and Udot_c is the derivative along that flow).
  bool z_F_held = false;
  FormationDegeneracy degeneracy = FormationDegeneracy::kNone;
};
using ControlOutput = ControlOutputT<double>;
using ControlOutputN = ControlOutputT<double, kAnyFormation>;

/// Which cluster space a controller's formation variables are
/// (docs/model.md §2): the paper's triangle (d1, d2, beta, xc, yc, theta;
/// three robots) or the virtual structure of N >= 2 robots (§2.7).
enum class FormationModel { kTriangle, kVirtualStructure };

struct CascadeConfig {
  CascadeKind kind;
  /// The cluster space and its robots (3 for the triangle; 2 … kMaxRobots
  /// for the virtual structure, whose formation gains then hold 2N values).
  FormationModel formation = FormationModel::kTriangle;
  int robots = 3;
  Gains gains;
  double a_m = 0.2;                   ///< point-of-interest distance, > 0
  Phi phi_model = phi_sets::paper();  ///< the compensator's parameters (M^, eta^)
  bool saturate = false;
  Saturation saturation;
  /// Conditional integration while the command saturates (docs/model.md
  /// §1.4): z_F stops while any command is clamped, z_V,k while command k is
  /// clamped and p~_k pushes it further out. Needs `saturate`.
  bool anti_windup = false;
};

class CascadeController {
 public:
  /// Throws InputError if a gain, a or phi_model is out of range.
  explicit CascadeController(const CascadeConfig& config);

  const CascadeConfig& config() const { return config_; }

  /// Outer law, eqs. (5) and (6)–(8), on any scalar type:
  ///   pd:  v = qdot_d + K1 q~
  ///   smc: s = lambda_pF q~ + lambda_iF z_F,
  ///        v = qdot_d + (lambda_iF/lambda_pF) q~ + (delta_c/lambda_pF) s/(|s| + boundary_F)
  /// and U_c = (J J_R)^-1 v. This function returns J and v; the solve is done
  /// by the caller (solve_outer) so that the derivative can reuse one LU.
  template <typename T>
  void outer_rhs(const Vec6T<T>& h, const Vec6T<T>& z_F, const Vec6T<T>& q_d,
                 const Vec6T<T>& qdot_d, Mat6T<T>& J, Vec6T<T>& v, Vec6T<T>& q_error) const;

  /// Outer law only, in double (sampled mode): fills out.q, q_error, U_c.
  void outer_double(const FormationState& x, const Vec6& z_F, const ReferenceSample& ref,
                    ControlOutput& out) const;
  /// The same with the sampled mode's z_F,k = z_F,k-1 + Ts q~_k formed inside
  /// from the q~ the law computes (docs/model.md §5.2), so that q~ is computed
  /// once per sample: z_F_previous is z_F,k-1. The caller updates its own
  /// z_F from out.q_error (filled even on a degenerate formation).
  void outer_sampled(const FormationState& x, const Vec6& z_F_previous, double sample_time_s,
                     const ReferenceSample& ref, ControlOutput& out) const;

  /// Inner law per robot i, eqs. (9)–(11) and (12)–(17), then saturation:
  ///   none: U_ref = U_c
  ///   di:   U_ref = M^ (Udot_c + QD tanh(U_c - U_r)) + eta^(U_r)
  ///   smcv: p~ = U_c - U_r, s = lambda_pV p~ + lambda_iV z_V,
  ///         U_ref = M^ ((lambda_iV/lambda_pV) p~ + Udot_c) + eta^(U_r)
  ///                 + lambda_pV M^-1 kV sig(s)      (eq. (17) as printed)
  /// `excess`, if given, receives the command before saturation minus after
  /// (ControlOutput::U_excess).
  Vec6 inner(const Vec6& U_c, const Vec6& Udot_c, const Vec6& U_r, const Vec6& z_V,
             Vec6* excess = nullptr) const;

  /// Anti-windup by conditional integration (docs/model.md §1.4), given what
  /// saturation cut off: z_F (every component drives every command through
  /// (J J_R)^-1) stops while any command is clamped; z_V,k, which drives
  /// command k alone and raises it with p~_k, stops while command k is
  /// clamped on the side p~_k pushes it to. Never without anti_windup, nor
  /// for an integral the cascade does not read (z_F: PD outer law; z_V: no
  /// SMCV inner law), so that those runs stay as they are.
  template <typename Excess>
  bool holds_z_F(const Excess& excess) const {
    return config_.anti_windup && config_.kind.outer == OuterLaw::kSmc &&
           (excess.array() != 0.0).any();
  }
  template <typename Excess>
  bool holds_z_V(const Excess& excess, int k, double p_error) const {
    return config_.anti_windup && config_.kind.inner == InnerLaw::kSmcv &&
           excess(k) * p_error > 0.0;
  }

  /// sig(s) of the configured switching function, elementwise.
  double switch_value(double s, double width) const;

  /// How z_F enters outer_closed_form: as a constant (double, sampled mode).
  /// A dual-number caller passes its own policy that gives z_F the
  /// derivative q~ along the flow (continuous mode). Called as
  /// integral(z_F_j, q~_j) with q~_j on the law's scalar.
  struct ConstantIntegral {
    template <typename Z, typename E>
    Z operator()(const Z& z_F, const E& /*zdot_F*/) const {
      return z_F;
    }
  };
  /// z_F,k = z_F,k-1 + Ts e_k (sampled mode), from the e_k the law computes.
  struct SampledIntegral {
    double Ts;
    template <typename E>
    E operator()(const E& z_previous, const E& e) const {
      return z_previous + Ts * e;
    }
  };

  /// The outer law on scalar T (double for the sampled mode, a one-direction
  /// dual number for the continuous mode, which then carries d/dt along the
  /// flow): q, q~ and y = hdot_c = J^-1 v by the closed-form inverse of the
  /// cluster Jacobian (docs/model.md §2.4). `integral(z_F_j, q~_j)` makes the
  /// scalar T of z_F's component j. Returns false if a geometric degeneracy
  /// of docs/model.md §2.5 holds (degeneracy says which); q and q~ are
  /// filled anyway. Uses the configured gains.
  template <typename T, typename Integral = ConstantIntegral>
  bool outer_closed_form(const Vec6T<T>& h, const Vec6& z_F, const Vec6T<T>& q_d,
                         const Vec6T<T>& qdot_d, Vec6T<T>& q, Vec6T<T>& q_error, Vec6T<T>& y,
                         FormationDegeneracy& degeneracy, Integral integral = {}) const {
    return outer_law(config_.gains, h, z_F, q_d, qdot_d, q, q_error, y, degeneracy, integral);
  }

  /// The same law with explicit gains `g` (Gains, or GainsT<G> on another
  /// scalar) and z_F of any scalar: the one implementation behind
  /// outer_closed_form, outer_double, outer_sampled and the gradient.
  template <typename T, typename GainSet, typename ZF, typename Integral>
  bool outer_law(const GainSet& g, const Vec6T<T>& h, const ZF& z_F, const Vec6T<T>& q_d,
                 const Vec6T<T>& qdot_d, Vec6T<T>& q, Vec6T<T>& q_error, Vec6T<T>& y,
                 FormationDegeneracy& degeneracy, Integral integral) const;

  /// The same law in the virtual-structure cluster space of N robots
  /// (docs/model.md §2.7, §4.7): q = f(h) and y = J^-1 v both explicit in
  /// O(N) (models/virtual_structure.hpp), v as above elementwise over the 2N
  /// variables. Degenerate only when robot 1 is at the centroid
  /// (rho1 < kMinLeaderRadius).
  template <typename T, typename GainSet, typename ZF, typename Integral>
  bool outer_law(const GainSet& g, const QVecT<T, kAnyFormation>& h, const ZF& z_F,
                 const QVecT<T, kAnyFormation>& q_d, const QVecT<T, kAnyFormation>& qdot_d,
                 QVecT<T, kAnyFormation>& q, QVecT<T, kAnyFormation>& q_error,
                 QVecT<T, kAnyFormation>& y, FormationDegeneracy& degeneracy,
                 Integral integral) const;

  /// inner() with explicit gains on any scalar S (the one implementation of
  /// eqs. (9)–(17) and the saturation of docs/model.md §1.4). Saturation is
  /// decided on the values: a clamped command is the constant limit, so its
  /// derivative is 0 there (exact wherever the command is not at a limit
  /// exactly). `excess` receives the values before minus after saturation.
  template <typename S, typename GainSet, int D>
  QVecT<S, D> inner_law(const GainSet& g, const QVecT<S, D>& U_c,
                        const std::type_identity_t<QVecT<S, D>>& Udot_c,
                        const std::type_identity_t<QVecT<S, D>>& U_r,
                        const std::type_identity_t<QVecT<S, D>>& z_V,
                        std::type_identity_t<QVecT<double, D>>* excess) const;

  /// sig(s) of the configured switching function on any scalar.
  template <typename S, typename W>
  S switch_law(const S& s, const W& width) const;

 private:
  /// lambda_iF / lambda_pF, delta_c / lambda_pF, lambda_iV / lambda_pV of g:
  /// the precomputed quotients for the configured gains (the simulator's
  /// path; the same divisions, so the same bits), formed here for others
  /// (the gradient's Jets).
  template <typename GainSet>
  auto smc_ratio(const GainSet& g, int j) const {
    if constexpr (std::is_same_v<GainSet, Gains>)
      if (&g == &config_.gains) return smc_ratio_(j);
    return g.lambda_iF(j) / g.lambda_pF(j);
  }
  template <typename GainSet>
  auto smc_gain(const GainSet& g, int j) const {
    if constexpr (std::is_same_v<GainSet, Gains>)
      if (&g == &config_.gains) return smc_gain_(j);
    return g.delta_c(j) / g.lambda_pF(j);
  }
  template <typename GainSet>
  auto smcv_ratio(const GainSet& g, int c) const {
    if constexpr (std::is_same_v<GainSet, Gains>)
      if (&g == &config_.gains) return smcv_ratio_(c);
    return g.lambda_iV(c) / g.lambda_pV(c);
  }

  /// v_j of eq. (5) or (6)–(8) for formation variable j, given q~_j and a
  /// function that makes z_F's component j (the one expression of both
  /// cluster spaces' outer laws).
  template <typename T, typename GainSet, typename MakeZ>
  T outer_velocity(const GainSet& g, int j, const T& qdot_d, const T& q_error,
                   MakeZ&& make_z) const {
    using std::abs;
    if (config_.kind.outer == OuterLaw::kPd) return qdot_d + g.k1(j) * q_error;
    const T z = make_z();  // zdot_F = q~
    const T s = g.lambda_pF(j) * q_error + g.lambda_iF(j) * z;
    return qdot_d + smc_ratio(g, j) * q_error + smc_gain(g, j) * s / (abs(s) + g.boundary_F(j));
  }

  CascadeConfig config_;
  FormationVec smc_ratio_;  ///< lambda_iF / lambda_pF
  FormationVec smc_gain_;   ///< delta_c / lambda_pF
  Vec2 smcv_ratio_;         ///< lambda_iV / lambda_pV
  Vec2 M_hat_;              ///< diag(phi1, phi2) of phi_model
};

// ---------------------------------------------------------------------------

template <typename T>
void CascadeController::outer_rhs(const Vec6T<T>& h, const Vec6T<T>& z_F, const Vec6T<T>& q_d,
                                  const Vec6T<T>& qdot_d, Mat6T<T>& J, Vec6T<T>& v,
                                  Vec6T<T>& q_error) const {
  using std::abs;
  const Vec6T<T> q = formation_q<T>(h);
  q_error = q_d - q;
  q_error(kTheta) = wrap_angle(q_error(kTheta));
  J = formation_jacobian<T>(h);
  const Gains& g = config_.gains;
  if (config_.kind.outer == OuterLaw::kPd) {
    for (int j = 0; j < 6; ++j) v(j) = qdot_d(j) + g.k1(j) * q_error(j);
  } else {
    for (int j = 0; j < 6; ++j) {
      const T s = g.lambda_pF(j) * q_error(j) + g.lambda_iF(j) * z_F(j);
      v(j) = qdot_d(j) + smc_ratio_(j) * q_error(j) + smc_gain_(j) * s / (abs(s) + g.boundary_F(j));
    }
  }
}

namespace detail {

/// The geometric checks of docs/model.md §2 (the same tests, in the same order, as
/// check_formation), on quantities the outer law computes anyway: d1, d2,
/// the cross product cross(r2 - r1, r3 - r1) and r1 - centroid = (X, Y).
inline FormationDegeneracy degeneracy_of(double ax, double ay, double bx, double by, double d1,
                                         double d2, double cross, double X, double Y) {
  constexpr double tol = 1e-6;
  const double ex = bx - ax, ey = by - ay;  // r3 - r2
  if (d1 < tol || d2 < tol || ex * ex + ey * ey < tol * tol)
    return FormationDegeneracy::kCoincident;
  if (std::abs(cross) < tol * (d1 * d2)) return FormationDegeneracy::kCollinear;
  if (X * X + Y * Y < tol * tol) return FormationDegeneracy::kLeaderAtCentroid;
  return FormationDegeneracy::kNone;
}

}  // namespace detail

// The closed-form solve of J y = v (J = dq/dh, docs/model.md §2). In the coordinates
// (c, a, b) — centroid, a = r2 - r1, b = r3 - r1 — the centroid rows of J are
// the identity and the other four rows depend on a, b only. Writing
// a = d1 (cos phi_a, sin phi_a), b = d2 (cos phi_b, sin phi_b):
//   d1' = v1, d2' = v2,
//   beta' = sgn (phi_b' - phi_a')       (sgn = sign of cross(a, b)),
//   theta' = T0 - phi_a' = v6,
// where T0 is theta' with phi_a' = 0 (a rotation of a and b together at rate w
// turns r1 - c at w and theta, measured from +y toward +x, at -w). So
//   phi_a' = T0 - v6,  phi_b' = phi_a' + sgn v3,
//   a' = (v1/d1) a + phi_a' a_perp,  b' = (v2/d2) b + phi_b' b_perp,
//   r1' = c' - (a' + b')/3,  r2' = r1' + a',  r3' = r1' + b',
// with a_perp = (-a_y, a_x). |det J| = 1/(d1 d2) != 0: the solve cannot fail
// where the geometric checks pass (d1, d2, |r1 - c| bounded away from 0), and
// costs three divisions instead of a 6×6 LU. On a Jet the same code gives the
// exact time derivative of J^-1 v along the flow.
template <typename T, typename GainSet, typename ZF, typename Integral>
bool CascadeController::outer_law(const GainSet& g, const Vec6T<T>& h, const ZF& z_F,
                                  const Vec6T<T>& q_d, const Vec6T<T>& qdot_d, Vec6T<T>& q,
                                  Vec6T<T>& q_error, Vec6T<T>& y, FormationDegeneracy& degeneracy,
                                  Integral integral) const {
  using std::abs;
  using std::atan2;
  using std::sqrt;
  // Forward kinematics, operation for operation as formation_q.
  const T ax = h(2) - h(0), ay = h(3) - h(1);  // a = r2 - r1
  const T bx = h(4) - h(0), by = h(5) - h(1);  // b = r3 - r1
  const T cross = ax * by - ay * bx;
  q(kD1) = sqrt(ax * ax + ay * ay);
  q(kD2) = sqrt(bx * bx + by * by);
  q(kBeta) = atan2(abs(cross), ax * bx + ay * by);
  q(kXc) = (h(0) + h(2) + h(4)) / 3.0;
  q(kYc) = (h(1) + h(3) + h(5)) / 3.0;
  const T X = h(0) - q(kXc), Y = h(1) - q(kYc);  // r1 - centroid
  q(kTheta) = atan2(X, Y);
  q_error = q_d - q;
  q_error(kTheta) = wrap_angle(q_error(kTheta));
  degeneracy = detail::degeneracy_of(scalar_value(ax), scalar_value(ay), scalar_value(bx),
                                     scalar_value(by), scalar_value(q(kD1)), scalar_value(q(kD2)),
                                     scalar_value(cross), scalar_value(X), scalar_value(Y));
  if (degeneracy != FormationDegeneracy::kNone) return false;

  // v of eq. (5) or (6)–(8).
  Vec6T<T> v;
  for (int j = 0; j < 6; ++j)
    v(j) =
        outer_velocity(g, j, qdot_d(j), q_error(j), [&] { return integral(z_F(j), q_error(j)); });

  // y = J^-1 v in closed form (see above).
  const double sgn = scalar_value(cross) >= 0.0 ? 1.0 : -1.0;
  const T ka = v(kD1) / q(kD1), kb = v(kD2) / q(kD2);
  const T wbeta = sgn * v(kBeta);
  const T a0x = ka * ax, a0y = ka * ay;                            // a' with phi_a' = 0
  const T b0x = kb * bx - wbeta * by, b0y = kb * by + wbeta * bx;  // b' with phi_a' = 0
  const T X0 = -(a0x + b0x) / 3.0, Y0 = -(a0y + b0y) / 3.0;        // (r1 - c)' then
  const T T0 = (Y * X0 - X * Y0) / (X * X + Y * Y);
  const T wa = T0 - v(kTheta);  // phi_a'
  const T dax = a0x - wa * ay, day = a0y + wa * ax;
  const T dbx = b0x - wa * by, dby = b0y + wa * bx;
  y(0) = v(kXc) - (dax + dbx) / 3.0;
  y(1) = v(kYc) - (day + dby) / 3.0;
  y(2) = y(0) + dax;
  y(3) = y(1) + day;
  y(4) = y(0) + dbx;
  y(5) = y(1) + dby;
  return true;
}

// The virtual structure's outer law (docs/model.md §4.7): the forward map and
// J^-1 v of models/virtual_structure.hpp, no solve.
template <typename T, typename GainSet, typename ZF, typename Integral>
bool CascadeController::outer_law(const GainSet& g, const QVecT<T, kAnyFormation>& h, const ZF& z_F,
                                  const QVecT<T, kAnyFormation>& q_d,
                                  const QVecT<T, kAnyFormation>& qdot_d, QVecT<T, kAnyFormation>& q,
                                  QVecT<T, kAnyFormation>& q_error, QVecT<T, kAnyFormation>& y,
                                  FormationDegeneracy& degeneracy, Integral integral) const {
  const int n = static_cast<int>(h.size());
  q.resize(n);
  q_error.resize(n);
  y.resize(n);
  cluster_q<T>(h, q);
  for (int j = 0; j < n; ++j) q_error(j) = q_d(j) - q(j);
  q_error(n - 1) = wrap_angle(q_error(n - 1));  // theta is q's last variable
  degeneracy = scalar_value(q(ClusterLayout::rho1())) < kMinLeaderRadius
                   ? FormationDegeneracy::kLeaderAtCentroid
                   : FormationDegeneracy::kNone;
  if (degeneracy != FormationDegeneracy::kNone) return false;
  QVecT<T, kAnyFormation> v(n);
  for (int j = 0; j < n; ++j)
    v(j) =
        outer_velocity(g, j, qdot_d(j), q_error(j), [&] { return integral(z_F(j), q_error(j)); });
  cluster_point_velocity<T>(q, v, y);
  return true;
}

template <typename S, typename W>
S CascadeController::switch_law(const S& s, const W& width) const {
  using std::abs;
  using std::tanh;
  switch (config_.gains.switch_function) {
    case SwitchFunction::kSigmoid: return s / (abs(s) + width);
    case SwitchFunction::kTanh: return tanh(s / width);
    case SwitchFunction::kSat: {
      // clamp(s / width, -1, 1), decided on the value (std::clamp's order).
      const S r = s / width;
      if (scalar_value(r) < -1.0) return S(-1.0);
      if (1.0 < scalar_value(r)) return S(1.0);
      return r;
    }
    case SwitchFunction::kSign:
      return S(scalar_value(s) > 0.0 ? 1.0 : (scalar_value(s) < 0.0 ? -1.0 : 0.0));
  }
  return S(0.0);
}

template <typename S, typename GainSet, int D>
QVecT<S, D> CascadeController::inner_law(const GainSet& g, const QVecT<S, D>& U_c,
                                         const std::type_identity_t<QVecT<S, D>>& Udot_c,
                                         const std::type_identity_t<QVecT<S, D>>& U_r,
                                         const std::type_identity_t<QVecT<S, D>>& z_V,
                                         std::type_identity_t<QVecT<double, D>>* excess) const {
  using std::tanh;
  const Phi& phi = config_.phi_model;
  const int robots = static_cast<int>(U_c.size()) / 2;
  // The direct-inverse law's tanh(p~): the triangle's six in one vector call,
  // N robots' one by one (std::tanh; the vector kernels are for six).
  QVecT<S, D> tanh_p_error, U_ref;  // every entry set below
  if constexpr (D == kAnyFormation) {
    tanh_p_error.resize(2 * robots);
    U_ref.resize(2 * robots);
  }
  if (config_.kind.inner == InnerLaw::kDi) {
    if constexpr (D == kTriangle) {
      tanh_p_error = tanh_each<S>(U_c - U_r);
    } else {
      for (int k = 0; k < 2 * robots; ++k) tanh_p_error(k) = tanh(U_c(k) - U_r(k));
    }
  }
  for (int i = 0; i < robots; ++i) {
    const int ku = 2 * i, kw = 2 * i + 1;
    if (config_.kind.inner == InnerLaw::kNone) {
      U_ref(ku) = U_c(ku);
      U_ref(kw) = U_c(kw);
      continue;
    }
    // eta^ at the measured velocities (docs/model.md §4.4), as eta_term.
    const S& u = U_r(ku);
    const S& w = U_r(kw);
    const S eta[2] = {-phi(2) * w * w + phi(3) * u, phi(4) * u * w + phi(5) * w};
    for (int c = 0; c < 2; ++c) {
      const int k = 2 * i + c;
      const S p_err = U_c(k) - U_r(k);
      if (config_.kind.inner == InnerLaw::kDi) {
        U_ref(k) = M_hat_(c) * (Udot_c(k) + g.QD(c) * tanh_p_error(k)) + eta[c];
      } else {
        const S s = g.lambda_pV(c) * p_err + g.lambda_iV(c) * z_V(k);
        U_ref(k) = M_hat_(c) * (smcv_ratio(g, c) * p_err + Udot_c(k)) + eta[c] +
                   g.lambda_pV(c) / M_hat_(c) * g.kV(c) * switch_law(s, g.switch_width(c));
      }
    }
  }
  if (excess) excess->setZero();
  if (config_.saturate) {
    // clamp(U_ref, -limit, limit) on the values (std::clamp's order).
    auto clamp = [](const S& x, double limit) {
      if (scalar_value(x) < -limit) return S(-limit);
      if (limit < scalar_value(x)) return S(limit);
      return x;
    };
    for (int i = 0; i < robots; ++i) {
      const double unclamped_u = scalar_value(U_ref(2 * i)),
                   unclamped_w = scalar_value(U_ref(2 * i + 1));
      U_ref(2 * i) = clamp(U_ref(2 * i), config_.saturation.u_max);
      U_ref(2 * i + 1) = clamp(U_ref(2 * i + 1), config_.saturation.w_max);
      if (excess) {
        (*excess)(2 * i) = unclamped_u - scalar_value(U_ref(2 * i));
        (*excess)(2 * i + 1) = unclamped_w - scalar_value(U_ref(2 * i + 1));
      }
    }
  }
  return U_ref;
}

}  // namespace formtune
