#include "formtune/controllers/cascade.hpp"

#include <algorithm>
#include <sstream>

#include "formtune/models/errors.hpp"

namespace formtune {

std::optional<CascadeKind> parse_cascade_name(std::string_view name) {
  if (name == "pd") return CascadeKind{OuterLaw::kPd, InnerLaw::kNone};
  if (name == "smc") return CascadeKind{OuterLaw::kSmc, InnerLaw::kNone};
  if (name == "pd-di") return CascadeKind{OuterLaw::kPd, InnerLaw::kDi};
  if (name == "pd-smcv") return CascadeKind{OuterLaw::kPd, InnerLaw::kSmcv};
  if (name == "smc-smcv") return CascadeKind{OuterLaw::kSmc, InnerLaw::kSmcv};
  if (name == "smc-di") return CascadeKind{OuterLaw::kSmc, InnerLaw::kDi};
  return std::nullopt;
}

std::string cascade_name(CascadeKind kind) {
  std::string name = kind.outer == OuterLaw::kPd ? "pd" : "smc";
  if (kind.inner == InnerLaw::kDi) name += "-di";
  if (kind.inner == InnerLaw::kSmcv) name += "-smcv";
  return name;
}

std::optional<SwitchFunction> parse_switch_function(std::string_view name) {
  if (name == "sigmoid") return SwitchFunction::kSigmoid;
  if (name == "tanh") return SwitchFunction::kTanh;
  if (name == "sat") return SwitchFunction::kSat;
  if (name == "sign") return SwitchFunction::kSign;
  return std::nullopt;
}

std::string_view switch_function_name(SwitchFunction f) {
  switch (f) {
    case SwitchFunction::kSigmoid: return "sigmoid";
    case SwitchFunction::kTanh: return "tanh";
    case SwitchFunction::kSat: return "sat";
    case SwitchFunction::kSign: return "sign";
  }
  return "sigmoid";
}

GainRef gain_by_name(Gains& g, std::string_view name) {
  if (name == "k1") return {g.k1.data(), 6};
  if (name == "lambda_pF") return {g.lambda_pF.data(), 6};
  if (name == "lambda_iF") return {g.lambda_iF.data(), 6};
  if (name == "delta_c") return {g.delta_c.data(), 6};
  if (name == "boundary_F") return {g.boundary_F.data(), 6};
  if (name == "QD") return {g.QD.data(), 2};
  if (name == "lambda_pV") return {g.lambda_pV.data(), 2};
  if (name == "lambda_iV") return {g.lambda_iV.data(), 2};
  if (name == "kV") return {g.kV.data(), 2};
  if (name == "switch_width") return {g.switch_width.data(), 2};
  return {};
}

bool cascade_uses_gain(CascadeKind kind, std::string_view name) {
  if (name == "k1") return kind.outer == OuterLaw::kPd;
  if (name == "lambda_pF" || name == "lambda_iF" || name == "delta_c" || name == "boundary_F")
    return kind.outer == OuterLaw::kSmc;
  if (name == "QD") return kind.inner == InnerLaw::kDi;
  if (name == "lambda_pV" || name == "lambda_iV" || name == "kV" || name == "switch_width")
    return kind.inner == InnerLaw::kSmcv;
  return false;
}

std::string validate_gains(const Gains& gains) {
  Gains copy = gains;
  for (const auto& info : kGainInfo) {
    const GainRef ref = gain_by_name(copy, info.name);
    for (int i = 0; i < ref.size; ++i) {
      if (!std::isfinite(ref.data[i]) || ref.data[i] <= 0.0) {
        std::ostringstream os;
        os << info.name << ": expected every value > 0, got " << ref.data[i];
        if (ref.size > 1) os << " at index " << i;
        return os.str();
      }
    }
  }
  return {};
}

CascadeController::CascadeController(const CascadeConfig& config) : config_(config) {
  if (const std::string bad = validate_gains(config.gains); !bad.empty())
    throw InputError("controller.gains." + bad);
  if (!(config.a_m > 0.0) || !std::isfinite(config.a_m))
    throw InputError("robot.a: expected a number > 0");
  if (!config.phi_model.allFinite() || !(config.phi_model(0) > 0.0) || !(config.phi_model(1) > 0.0))
    throw InputError("robot.phi_model: expected 6 finite numbers with phi1, phi2 > 0");
  if (config.saturate && !(config.saturation.u_max > 0.0 && config.saturation.w_max > 0.0))
    throw InputError("robot.saturation: expected u_max > 0 and w_max > 0");
  const Gains& g = config.gains;
  smc_ratio_ = g.lambda_iF.cwiseQuotient(g.lambda_pF);
  smc_gain_ = g.delta_c.cwiseQuotient(g.lambda_pF);
  smcv_ratio_ = g.lambda_iV.cwiseQuotient(g.lambda_pV);
  M_hat_ = Vec2(config.phi_model(0), config.phi_model(1));
}

namespace {

/// The geometric checks of docs/model.md §2 (the same tests, in the same order, as
/// check_formation), on quantities the outer law computes anyway: d1, d2,
/// the cross product cross(r2 - r1, r3 - r1) and r1 - centroid = (X, Y).
FormationDegeneracy degeneracy_of(double ax, double ay, double bx, double by, double d1,
                                  double d2, double cross, double X, double Y) {
  constexpr double tol = 1e-6;
  const double ex = bx - ax, ey = by - ay;  // r3 - r2
  if (d1 < tol || d2 < tol || ex * ex + ey * ey < tol * tol) return FormationDegeneracy::kCoincident;
  if (std::abs(cross) < tol * (d1 * d2)) return FormationDegeneracy::kCollinear;
  if (X * X + Y * Y < tol * tol) return FormationDegeneracy::kLeaderAtCentroid;
  return FormationDegeneracy::kNone;
}

/// A scalar with the given value and, on a Jet, the given derivative.
template <typename T>
T with_derivative(double value, double derivative);
template <>
double with_derivative<double>(double value, double) {
  return value;
}
template <>
ceres::Jet<double, 1> with_derivative<ceres::Jet<double, 1>>(double value, double derivative) {
  ceres::Jet<double, 1> j(value, 0);
  j.v(0) = derivative;
  return j;
}

}  // namespace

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
template <typename T>
bool CascadeController::outer_closed_form(const Vec6T<T>& h, const Vec6& z_F,
                                          const Vec6T<T>& q_d, const Vec6T<T>& qdot_d,
                                          Vec6T<T>& q, Vec6T<T>& q_error, Vec6T<T>& y,
                                          FormationDegeneracy& degeneracy) const {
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
  degeneracy = degeneracy_of(scalar_value(ax), scalar_value(ay), scalar_value(bx),
                             scalar_value(by), scalar_value(q(kD1)), scalar_value(q(kD2)),
                             scalar_value(cross), scalar_value(X), scalar_value(Y));
  if (degeneracy != FormationDegeneracy::kNone) return false;

  // v of eq. (5) or (6)–(8).
  const Gains& g = config_.gains;
  Vec6T<T> v;
  if (config_.kind.outer == OuterLaw::kPd) {
    for (int j = 0; j < 6; ++j) v(j) = qdot_d(j) + g.k1(j) * q_error(j);
  } else {
    for (int j = 0; j < 6; ++j) {
      const T z = with_derivative<T>(z_F(j), scalar_value(q_error(j)));  // zdot_F = q~
      const T s = g.lambda_pF(j) * q_error(j) + g.lambda_iF(j) * z;
      v(j) = qdot_d(j) + smc_ratio_(j) * q_error(j) + smc_gain_(j) * s / (abs(s) + g.boundary_F(j));
    }
  }

  // y = J^-1 v in closed form (see above).
  const double sgn = scalar_value(cross) >= 0.0 ? 1.0 : -1.0;
  const T ka = v(kD1) / q(kD1), kb = v(kD2) / q(kD2);
  const T wbeta = sgn * v(kBeta);
  const T a0x = ka * ax, a0y = ka * ay;                         // a' with phi_a' = 0
  const T b0x = kb * bx - wbeta * by, b0y = kb * by + wbeta * bx;  // b' with phi_a' = 0
  const T X0 = -(a0x + b0x) / 3.0, Y0 = -(a0y + b0y) / 3.0;      // (r1 - c)' then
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

void CascadeController::outer_double(const FormationState& x, const Vec6& z_F,
                                     const ReferenceSample& ref, ControlOutput& out) const {
  Vec6 y;
  if (!outer_closed_form<double>(x.h, z_F, ref.q_d, ref.qdot_d, out.q, out.q_error, y,
                                 out.degeneracy))
    return;
  if (!y.allFinite()) {
    out.degeneracy = FormationDegeneracy::kSingularJacobian;
    return;
  }
  out.U_c = robot_velocities_from_points<double>(x.psi, y, config_.a_m);
}

void CascadeController::step_continuous(const FormationState& x, const Vec6& z_F,
                                        const Vec6& z_V, const ReferenceSample& ref,
                                        ControlOutput& out) const {
  using Jet = ceres::Jet<double, 1>;
  const double a_m = config_.a_m;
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
  const bool ok =
      outer_closed_form<Jet>(h_j, z_F, qd_j, qdotd_j, q_j, q_error_j, y_j, out.degeneracy);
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
  out.U_ref = inner(out.U_c, out.Udot_c, x.U, z_V);
}

double CascadeController::switch_value(double s, double width) const {
  switch (config_.gains.switch_function) {
    case SwitchFunction::kSigmoid: return s / (std::abs(s) + width);
    case SwitchFunction::kTanh: return std::tanh(s / width);
    case SwitchFunction::kSat: return std::clamp(s / width, -1.0, 1.0);
    case SwitchFunction::kSign: return s > 0.0 ? 1.0 : (s < 0.0 ? -1.0 : 0.0);
  }
  return 0.0;
}

Vec6 CascadeController::inner(const Vec6& U_c, const Vec6& Udot_c, const Vec6& U_r,
                              const Vec6& z_V) const {
  const Gains& g = config_.gains;
  const Phi& phi = config_.phi_model;
  Vec6 U_ref;
  for (int i = 0; i < 3; ++i) {
    const int ku = 2 * i, kw = 2 * i + 1;
    if (config_.kind.inner == InnerLaw::kNone) {
      U_ref(ku) = U_c(ku);
      U_ref(kw) = U_c(kw);
      continue;
    }
    const Velocity eta = eta_term<double>(phi, U_r(ku), U_r(kw));
    for (int c = 0; c < 2; ++c) {
      const int k = 2 * i + c;
      const double p_err = U_c(k) - U_r(k);
      if (config_.kind.inner == InnerLaw::kDi) {
        U_ref(k) = M_hat_(c) * (Udot_c(k) + g.QD(c) * std::tanh(p_err)) + eta(c);
      } else {
        const double s = g.lambda_pV(c) * p_err + g.lambda_iV(c) * z_V(k);
        U_ref(k) = M_hat_(c) * (smcv_ratio_(c) * p_err + Udot_c(k)) + eta(c) +
                   g.lambda_pV(c) / M_hat_(c) * g.kV(c) * switch_value(s, g.switch_width(c));
      }
    }
  }
  if (config_.saturate) {
    for (int i = 0; i < 3; ++i) {
      U_ref(2 * i) = std::clamp(U_ref(2 * i), -config_.saturation.u_max, config_.saturation.u_max);
      U_ref(2 * i + 1) =
          std::clamp(U_ref(2 * i + 1), -config_.saturation.w_max, config_.saturation.w_max);
    }
  }
  return U_ref;
}

}  // namespace formtune
