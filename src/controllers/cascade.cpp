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
  if (config.anti_windup && !config.saturate)
    throw InputError(
        "controller.anti_windup: expected robot.saturation (without it no command saturates)");
  const Gains& g = config.gains;
  smc_ratio_ = g.lambda_iF.cwiseQuotient(g.lambda_pF);
  smc_gain_ = g.delta_c.cwiseQuotient(g.lambda_pF);
  smcv_ratio_ = g.lambda_iV.cwiseQuotient(g.lambda_pV);
  M_hat_ = Vec2(config.phi_model(0), config.phi_model(1));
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

void CascadeController::outer_sampled(const FormationState& x, const Vec6& z_F_previous,
                                      double sample_time_s, const ReferenceSample& ref,
                                      ControlOutput& out) const {
  // z_F,k = z_F,k-1 + Ts e_k, as SampledController adds it to its own state.
  Vec6 y;
  if (!outer_closed_form<double>(x.h, z_F_previous, ref.q_d, ref.qdot_d, out.q, out.q_error, y,
                                 out.degeneracy, SampledIntegral{sample_time_s}))
    return;
  if (!y.allFinite()) {
    out.degeneracy = FormationDegeneracy::kSingularJacobian;
    return;
  }
  out.U_c = robot_velocities_from_points<double>(x.psi, y, config_.a_m);
}

double CascadeController::switch_value(double s, double width) const {
  return switch_law(s, width);
}

Vec6 CascadeController::inner(const Vec6& U_c, const Vec6& Udot_c, const Vec6& U_r, const Vec6& z_V,
                              Vec6* excess) const {
  return inner_law<double>(config_.gains, U_c, Udot_c, U_r, z_V, excess);
}

}  // namespace formtune
