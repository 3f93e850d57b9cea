// The continuous-mode control step (docs/model.md §5.1) on any value scalar S:
// double for the simulator, a ceres::Jet seeded with directions in the gains
// for the exact gradient (sensitivity.cpp). Internal to formtune_simulation,
// included by the sources that instantiate it (it needs Ceres's headers).
#pragma once

#include <ceres/jet.h>

#include <cmath>
#include <type_traits>

#include "formtune/controllers/vector_math.hpp"
#include "formtune/simulation/continuous_control.hpp"
#include "formtune/simulation/detail/closed_loop.hpp"  // all_values_finite
#include "formtune/simulation/detail/nested_jet.ipp"

namespace formtune::detail {

/// z_F enters the outer law with its derivative along the flow, zdot_F = q~,
/// or 0 while anti-windup holds it.
template <typename S>
struct FlowIntegral {
  bool held = false;
  template <typename TJ>
  TJ operator()(const S& z_F, const TJ& q_error) const {
    TJ z(z_F, 0);
    z.v(0) = held ? S(0.0) : q_error.a;
    return z;
  }
};

/// One pass of the cascade with z_F integrating (held = false) or held: the
/// outer law on a one-direction Jet over S whose dual part is d/dt along the
/// flow, so its dual part of U_c is Udot_c.
template <typename S, typename GainSet, int D>
void cascade_pass(const CascadeController& controller, const GainSet& g,
                  const FormationStateT<S, D>& x, const QVecT<S, D>& z_F, const QVecT<S, D>& z_V,
                  const ReferenceSampleT<D>& ref, bool z_F_held, ControlOutputT<S, D>& out) {
  using TJ = ceres::Jet<S, 1>;
  using VecJ = QVecT<TJ, D>;
  const double a_m = controller.config().a_m;
  const int robots = robots_of<D>(static_cast<int>(x.h.size())), n = 2 * robots;
  // One sin/cos per heading, shared by hdot = J_R U and by J_R^-1 below; the
  // triangle's three in one vector call (sin_cos_each), N robots' one by one.
  // A dual number's parts are cos' = -sin psi', sin' = cos psi', as Ceres's,
  // so the gradient's pass keeps the simulator's values.
  S c[D == kTriangle ? 3 : kMaxRobots], s[D == kTriangle ? 3 : kMaxRobots];
  if constexpr (D == kTriangle) {
    const S psi[3] = {x.psi(0), x.psi(1), x.psi(2)};
    S c3[3], s3[3];
    sin_cos_each(psi, s3, c3);
    for (int i = 0; i < 3; ++i) {
      c[i] = c3[i];
      s[i] = s3[i];
    }
  } else {
    using std::cos;
    using std::sin;
    for (int i = 0; i < robots; ++i) {
      c[i] = cos(x.psi(i));
      s[i] = sin(x.psi(i));
    }
  }
  // Seed every input of the outer law with its time derivative along the flow:
  // hdot = J_R U_r, the reference's qdot_d and qddot_d (zdot_F = q~ is seeded
  // inside the outer law, once q~ is known).
  VecJ h_j = sized_vector<VecJ>(n), qd_j = sized_vector<VecJ>(n), qdotd_j = sized_vector<VecJ>(n);
  for (int i = 0; i < robots; ++i) {
    const S& u = x.U(2 * i);
    const S& w = x.U(2 * i + 1);
    h_j(2 * i) = TJ(x.h(2 * i), 0);
    h_j(2 * i).v(0) = c[i] * u - a_m * s[i] * w;
    h_j(2 * i + 1) = TJ(x.h(2 * i + 1), 0);
    h_j(2 * i + 1).v(0) = s[i] * u + a_m * c[i] * w;
    out.h_dot(2 * i) = h_j(2 * i).v(0);
    out.h_dot(2 * i + 1) = h_j(2 * i + 1).v(0);
  }
  for (int k = 0; k < n; ++k) {
    qd_j(k) = TJ(S(ref.q_d(k)), 0);
    qd_j(k).v(0) = S(ref.qdot_d(k));
    qdotd_j(k) = TJ(S(ref.qdot_d(k)), 0);
    qdotd_j(k).v(0) = S(ref.qddot_d(k));
  }
  VecJ q_j = sized_vector<VecJ>(n), q_error_j = sized_vector<VecJ>(n), y_j = sized_vector<VecJ>(n);
  const bool ok = controller.outer_law(g, h_j, z_F, qd_j, qdotd_j, q_j, q_error_j, y_j,
                                       out.degeneracy, FlowIntegral<S>{z_F_held});
  for (int k = 0; k < n; ++k) {
    out.q(k) = q_j(k).a;
    out.q_error(k) = q_error_j(k).a;
  }
  if (!ok) return;

  // U_c = J_R(psi)^-1 y with the closed-form 2×2 block inverses, psidot = w.
  for (int i = 0; i < robots; ++i) {
    const S& w = x.U(2 * i + 1);
    TJ cj(c[i], 0), sj(s[i], 0);
    cj.v(0) = -s[i] * w;
    sj.v(0) = c[i] * w;
    const TJ U = cj * y_j(2 * i) + sj * y_j(2 * i + 1);
    const TJ W = (-sj * y_j(2 * i) + cj * y_j(2 * i + 1)) / a_m;
    out.U_c(2 * i) = U.a;
    out.Udot_c(2 * i) = U.v(0);
    out.U_c(2 * i + 1) = W.a;
    out.Udot_c(2 * i + 1) = W.v(0);
  }
  if (!all_values_finite(out.U_c) || !all_values_finite(out.Udot_c)) {
    out.degeneracy = FormationDegeneracy::kSingularJacobian;
    return;
  }
  out.U_ref = controller.inner_law<S>(g, out.U_c, out.Udot_c, x.U, z_V, &out.U_excess);
}

/// cascade_pass with every call inside inlined (the laws and the Jet
/// arithmetic), for S = ceres::Jet: the gradient's nested dual numbers. GCC
/// otherwise leaves some of Ceres's and Eigen's small operators out of line,
/// depending on what else the translation unit holds: the continuous
/// gradient episode (BM_EpisodeGradient/…/continuous) was 4–5 % slower for
/// it after the re-layering, and is 10 % faster flattened. The plain-double
/// pass (the simulator's) is not flattened: there it made the continuous
/// right-hand side 6–7 % slower (reports/benchmarks/README.md, "The
/// re-layering, same-run"). Inlining changes no number: no fast-math, and no
/// FP contraction under -std=c++20.
// Not under a sanitizer: instrumenting the flattened nested-Jet pass takes
// GCC over ten minutes and gigabytes for sensitivity.cpp alone (8 s without
// sanitizers), and a sanitizer build is not timed.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FORMTUNE_FLATTEN_JET_PASS
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define FORMTUNE_FLATTEN_JET_PASS
#endif
#endif
#ifndef FORMTUNE_FLATTEN_JET_PASS
#define FORMTUNE_FLATTEN_JET_PASS [[gnu::flatten]]
#endif

template <typename S, typename GainSet, int D>
FORMTUNE_FLATTEN_JET_PASS void cascade_pass_flattened(const CascadeController& controller,
                                                      const GainSet& g,
                                                      const FormationStateT<S, D>& x,
                                                      const QVecT<S, D>& z_F,
                                                      const QVecT<S, D>& z_V,
                                                      const ReferenceSampleT<D>& ref,
                                                      bool z_F_held, ControlOutputT<S, D>& out) {
  cascade_pass(controller, g, x, z_F, z_V, ref, z_F_held, out);
}

/// step_continuous on the scalar S with the gains g (Gains or GainsT<S>).
template <typename S, typename GainSet, int D>
void step_continuous_t(const CascadeController& controller, const GainSet& g,
                       const FormationStateT<S, D>& x, const QVecT<S, D>& z_F,
                       const QVecT<S, D>& z_V, const ReferenceSampleT<D>& ref,
                       ControlOutputT<S, D>& out) {
  auto pass = [&](bool z_F_held) {
    if constexpr (std::is_same_v<S, double>)
      cascade_pass(controller, g, x, z_F, z_V, ref, z_F_held, out);
    else
      cascade_pass_flattened(controller, g, x, z_F, z_V, ref, z_F_held, out);
  };
  out.z_F_held = false;
  out.degeneracy = FormationDegeneracy::kNone;
  pass(false);
  if (out.degeneracy != FormationDegeneracy::kNone || !controller.holds_z_F(out.U_excess)) return;
  // Anti-windup holds z_F (SMC outer law only): zdot_F = 0 along this flow,
  // so Udot_c, and the command, are taken again along the held flow.
  out.z_F_held = true;
  pass(true);
}

}  // namespace formtune::detail
