#include "formtune/simulation/continuous_control.hpp"

#include <ceres/jet.h>

#include <cmath>

namespace formtune {

namespace {

using Jet = ceres::Jet<double, 1>;

/// z_F enters the outer law with its derivative along the flow, zdot_F = q~,
/// or 0 while anti-windup holds it.
struct FlowIntegral {
  bool held = false;
  Jet operator()(double z_F, double zdot_F) const {
    Jet z(z_F, 0);
    z.v(0) = held ? 0.0 : zdot_F;
    return z;
  }
};

/// One pass of the cascade with z_F integrating (held = false) or held.
void cascade_pass(const CascadeController& controller, const FormationState& x, const Vec6& z_F,
                  const Vec6& z_V, const ReferenceSample& ref, bool z_F_held, ControlOutput& out) {
  const double a_m = controller.config().a_m;
  // One sin/cos per heading, shared by hdot = J_R U and by J_R^-1 below.
  double c[3], s[3];
  for (int i = 0; i < 3; ++i) {
    c[i] = std::cos(x.psi(i));
    s[i] = std::sin(x.psi(i));
  }
  // Seed every input of the outer law with its time derivative along the flow:
  // hdot = J_R U_r, the reference's qdot_d and qddot_d (zdot_F = q~ is seeded
  // inside the outer law, once q~ is known).
  Vec6T<Jet> h_j, qd_j, qdotd_j;
  for (int i = 0; i < 3; ++i) {
    const double u = x.U(2 * i), w = x.U(2 * i + 1);
    h_j(2 * i) = Jet(x.h(2 * i), 0);
    h_j(2 * i).v(0) = c[i] * u - a_m * s[i] * w;
    h_j(2 * i + 1) = Jet(x.h(2 * i + 1), 0);
    h_j(2 * i + 1).v(0) = s[i] * u + a_m * c[i] * w;
  }
  for (int k = 0; k < 6; ++k) {
    qd_j(k) = Jet(ref.q_d(k), 0);
    qd_j(k).v(0) = ref.qdot_d(k);
    qdotd_j(k) = Jet(ref.qdot_d(k), 0);
    qdotd_j(k).v(0) = ref.qddot_d(k);
  }
  Vec6T<Jet> q_j, q_error_j, y_j;
  const bool ok = controller.outer_closed_form<Jet>(h_j, z_F, qd_j, qdotd_j, q_j, q_error_j, y_j,
                                                    out.degeneracy, FlowIntegral{z_F_held});
  for (int k = 0; k < 6; ++k) {
    out.q(k) = q_j(k).a;
    out.q_error(k) = q_error_j(k).a;
  }
  if (!ok) return;

  // U_c = J_R(psi)^-1 y with the closed-form 2×2 block inverses, psidot = w.
  for (int i = 0; i < 3; ++i) {
    const double w = x.U(2 * i + 1);
    Jet cj(c[i], 0), sj(s[i], 0);
    cj.v(0) = -s[i] * w;
    sj.v(0) = c[i] * w;
    const Jet U = cj * y_j(2 * i) + sj * y_j(2 * i + 1);
    const Jet W = (-sj * y_j(2 * i) + cj * y_j(2 * i + 1)) / a_m;
    out.U_c(2 * i) = U.a;
    out.Udot_c(2 * i) = U.v(0);
    out.U_c(2 * i + 1) = W.a;
    out.Udot_c(2 * i + 1) = W.v(0);
  }
  if (!out.U_c.allFinite() || !out.Udot_c.allFinite()) {
    out.degeneracy = FormationDegeneracy::kSingularJacobian;
    return;
  }
  out.U_ref = controller.inner(out.U_c, out.Udot_c, x.U, z_V, &out.U_excess);
}

}  // namespace

void step_continuous(const CascadeController& controller, const FormationState& x,
                     const Vec6& z_F, const Vec6& z_V, const ReferenceSample& ref,
                     ControlOutput& out) {
  out.z_F_held = false;
  out.degeneracy = FormationDegeneracy::kNone;
  cascade_pass(controller, x, z_F, z_V, ref, false, out);
  if (out.degeneracy != FormationDegeneracy::kNone || !controller.holds_z_F(out.U_excess)) return;
  // Anti-windup holds z_F: zdot_F = 0 along this flow. The SMC outer law
  // reads z_F, so its Udot_c (and the command) is taken again along the held
  // flow; the PD law does not, and its command stands.
  out.z_F_held = true;
  if (controller.config().kind.outer == OuterLaw::kSmc) cascade_pass(controller, x, z_F, z_V, ref, true, out);
}

}  // namespace formtune
