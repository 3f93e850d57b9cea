// The cascaded formation controller (docs/model.md §4): outer formation law → inner
// dynamic compensation, one law configured by a CascadeKind and Gains.
//
// The controller is a const description (gains, a, phi_model); the integral
// states z_F, z_V are passed in by the caller (the simulator keeps them in its
// ODE state or in its sampled-data state), so one object serves any number of
// concurrent simulations and the step allocates nothing.
#pragma once

#include <ceres/jet.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>

#include "formtune/controllers/gains.hpp"
#include "formtune/models/formation.hpp"
#include "formtune/models/reference.hpp"
#include "formtune/models/robot.hpp"

namespace formtune {

template <typename T>
using Vec3T = Eigen::Matrix<T, 3, 1>;
using Vec3 = Vec3T<double>;

/// Positions h and headings psi of the three robots, and their velocities U.
struct FormationState {
  Vec6 h = Vec6::Zero();    ///< [x1 y1 x2 y2 x3 y3] [m]
  Vec3 psi = Vec3::Zero();  ///< headings [rad]
  Vec6 U = Vec6::Zero();    ///< [u1 w1 u2 w2 u3 w3] measured velocities
};

/// Optional command saturation |u_ref| <= u_max, |w_ref| <= w_max (docs/model.md §1).
struct Saturation {
  double u_max = 0.0;  ///< [m/s]
  double w_max = 0.0;  ///< [rad/s]
};

/// What one evaluation of the cascade produces.
struct ControlOutput {
  Vec6 q = Vec6::Zero();        ///< formation variables
  Vec6 q_error = Vec6::Zero();  ///< q~ = q_d - q, theta wrapped to (-pi, pi]
  Vec6 U_c = Vec6::Zero();      ///< outer-law command
  Vec6 Udot_c = Vec6::Zero();   ///< its time derivative (AD in continuous mode)
  Vec6 U_ref = Vec6::Zero();    ///< command sent to the robots (after saturation)
  FormationDegeneracy degeneracy = FormationDegeneracy::kNone;
};

struct CascadeConfig {
  CascadeKind kind;
  Gains gains;
  double a_m = 0.2;               ///< point-of-interest distance, > 0
  Phi phi_model = phi_sets::paper();  ///< the compensator's parameters (M^, eta^)
  bool saturate = false;
  Saturation saturation;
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

  /// Continuous mode (docs/model.md §5): U_c and its exact time derivative along the
  /// closed-loop flow (hdot = J_R U_r, psidot = w, zdot_F = q~, and qdot_d,
  /// qddot_d from the reference), by forward-mode AD with a one-direction
  /// ceres::Jet. The linear solve is differentiated by the identity
  /// d(J^-1 v) = J^-1 (dv - dJ J^-1 v) on one LU of J. Then the inner law with
  /// that Udot_c and the given z_V.
  void step_continuous(const FormationState& x, const Vec6& z_F, const Vec6& z_V,
                       const ReferenceSample& ref, ControlOutput& out) const;

  /// Outer law only, in double (sampled mode): fills out.q, q_error, U_c.
  void outer_double(const FormationState& x, const Vec6& z_F, const ReferenceSample& ref,
                    ControlOutput& out) const;

  /// Inner law per robot i, eqs. (9)–(11) and (12)–(17), then saturation:
  ///   none: U_ref = U_c
  ///   di:   U_ref = M^ (Udot_c + QD tanh(U_c - U_r)) + eta^(U_r)
  ///   smcv: p~ = U_c - U_r, s = lambda_pV p~ + lambda_iV z_V,
  ///         U_ref = M^ ((lambda_iV/lambda_pV) p~ + Udot_c) + eta^(U_r)
  ///                 + lambda_pV M^-1 kV sig(s)      (eq. (17) as printed)
  Vec6 inner(const Vec6& U_c, const Vec6& Udot_c, const Vec6& U_r, const Vec6& z_V) const;

  /// sig(s) of the configured switching function, elementwise.
  double switch_value(double s, double width) const;

 private:
  CascadeConfig config_;
  /// The outer law on scalar T (double for the sampled mode, a one-direction
  /// Jet for the continuous mode, which then carries d/dt along the flow):
  /// q, q~ and y = hdot_c = J^-1 v by the closed-form inverse of the cluster
  /// Jacobian (see cascade.cpp). z_F's derivative along the flow is q~, which
  /// this function seeds itself. Returns false if a geometric degeneracy of
  /// docs/model.md §2 holds (out_degeneracy says which); q and q~ are filled anyway.
  template <typename T>
  bool outer_closed_form(const Vec6T<T>& h, const Vec6& z_F, const Vec6T<T>& q_d,
                         const Vec6T<T>& qdot_d, Vec6T<T>& q, Vec6T<T>& q_error, Vec6T<T>& y,
                         FormationDegeneracy& out_degeneracy) const;

  Vec6 smc_ratio_;  ///< lambda_iF / lambda_pF
  Vec6 smc_gain_;   ///< delta_c / lambda_pF
  Vec2 smcv_ratio_;  ///< lambda_iV / lambda_pV
  Vec2 M_hat_;       ///< diag(phi1, phi2) of phi_model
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

}  // namespace formtune
