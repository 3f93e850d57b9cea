#include "controllers/cascade.hpp"

#include <algorithm>
#include <sstream>

#include "models/errors.hpp"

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

/// The pivot test behind "the linear solve of J J_R is numerically singular"
/// (SPEC §2): J_R has det a^3 > 0, so only J can be singular. A pivot below
/// 1e-12 of the largest entry of J means the solve has lost all accuracy.
bool lu_is_singular(const Eigen::PartialPivLU<Mat6>& lu, const Mat6& J) {
  const double scale = J.cwiseAbs().maxCoeff();
  const double min_pivot = lu.matrixLU().diagonal().cwiseAbs().minCoeff();
  return !(min_pivot > 1e-12 * scale);
}

}  // namespace

void CascadeController::outer_double(const FormationState& x, const Vec6& z_F,
                                     const ReferenceSample& ref, ControlOutput& out) const {
  out.degeneracy = check_formation(x.h);
  out.q = formation_q<double>(x.h);
  out.q_error = ref.q_d - out.q;
  out.q_error(kTheta) = wrap_angle(out.q_error(kTheta));
  if (out.degeneracy != FormationDegeneracy::kNone) return;
  Mat6 J;
  Vec6 v, q_error;
  outer_rhs<double>(x.h, z_F, ref.q_d, ref.qdot_d, J, v, q_error);
  const Eigen::PartialPivLU<Mat6> lu(J);
  if (lu_is_singular(lu, J)) {
    out.degeneracy = FormationDegeneracy::kSingularJacobian;
    return;
  }
  const Vec6 y = lu.solve(v);
  out.U_c = robot_velocities_from_points<double>(x.psi, y, config_.a_m);
}

void CascadeController::step_continuous(const FormationState& x, const Vec6& z_F,
                                        const Vec6& z_V, const ReferenceSample& ref,
                                        ControlOutput& out) const {
  using Jet = ceres::Jet<double, 1>;
  out.degeneracy = check_formation(x.h);
  out.q = formation_q<double>(x.h);
  out.q_error = ref.q_d - out.q;
  out.q_error(kTheta) = wrap_angle(out.q_error(kTheta));
  if (out.degeneracy != FormationDegeneracy::kNone) return;

  // Seed every input of the outer law with its time derivative along the flow.
  const Vec6 hdot = robot_point_velocities<double>(x.psi, x.U, config_.a_m);
  Vec6T<Jet> h_j, zF_j, qd_j, qdotd_j;
  Vec3T<Jet> psi_j;
  for (int k = 0; k < 6; ++k) {
    h_j(k) = Jet(x.h(k), 0);
    h_j(k).v(0) = hdot(k);
    zF_j(k) = Jet(z_F(k), 0);
    zF_j(k).v(0) = out.q_error(k);  // zdot_F = q~
    qd_j(k) = Jet(ref.q_d(k), 0);
    qd_j(k).v(0) = ref.qdot_d(k);
    qdotd_j(k) = Jet(ref.qdot_d(k), 0);
    qdotd_j(k).v(0) = ref.qddot_d(k);
  }
  for (int i = 0; i < 3; ++i) {
    psi_j(i) = Jet(x.psi(i), 0);
    psi_j(i).v(0) = x.U(2 * i + 1);  // psidot = w
  }

  Mat6T<Jet> J_j;
  Vec6T<Jet> v_j, q_error_j;
  outer_rhs<Jet>(h_j, zF_j, qd_j, qdotd_j, J_j, v_j, q_error_j);

  Mat6 J, Jdot;
  Vec6 v, vdot;
  for (int r = 0; r < 6; ++r) {
    v(r) = v_j(r).a;
    vdot(r) = v_j(r).v(0);
    for (int c = 0; c < 6; ++c) {
      J(r, c) = J_j(r, c).a;
      Jdot(r, c) = J_j(r, c).v(0);
    }
  }
  const Eigen::PartialPivLU<Mat6> lu(J);
  if (lu_is_singular(lu, J)) {
    out.degeneracy = FormationDegeneracy::kSingularJacobian;
    return;
  }
  const Vec6 y = lu.solve(v);
  const Vec6 ydot = lu.solve(vdot - Jdot * y);
  Vec6T<Jet> y_j;
  for (int k = 0; k < 6; ++k) {
    y_j(k) = Jet(y(k), 0);
    y_j(k).v(0) = ydot(k);
  }
  const Vec6T<Jet> Uc_j = robot_velocities_from_points<Jet>(psi_j, y_j, config_.a_m);
  for (int k = 0; k < 6; ++k) {
    out.U_c(k) = Uc_j(k).a;
    out.Udot_c(k) = Uc_j(k).v(0);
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
