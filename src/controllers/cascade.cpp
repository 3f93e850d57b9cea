#include "formtune/controllers/cascade.hpp"

#include <algorithm>
#include <cassert>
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
  GainRef ref;
  for_each_gain(g, [&](const GainInfo& info, auto& member) {
    if (info.name == name) ref = {member.data(), static_cast<int>(member.size())};
  });
  return ref;
}

bool cascade_uses_gain(CascadeKind kind, std::string_view name) {
  const GainInfo* info = gain_info(name);
  if (!info) return false;
  switch (info->used_by) {
    case GainUser::kPdOuter: return kind.outer == OuterLaw::kPd;
    case GainUser::kSmcOuter: return kind.outer == OuterLaw::kSmc;
    case GainUser::kDiInner: return kind.inner == InnerLaw::kDi;
    case GainUser::kSmcvInner: return kind.inner == InnerLaw::kSmcv;
  }
  return false;
}

std::string validate_gains(const Gains& gains) {
  std::string problem;
  for_each_gain(gains, [&](const GainInfo& info, const auto& member) {
    assert(info.per_formation_variable() || member.size() == info.channel_size);
    for (int i = 0; i < member.size() && problem.empty(); ++i) {
      if (!std::isfinite(member(i)) || member(i) <= 0.0) {
        std::ostringstream os;
        os << info.name << ": expected every value > 0, got " << member(i);
        if (member.size() > 1) os << " at index " << i;
        problem = os.str();
      }
    }
  });
  return problem;
}

Gains virtual_structure_gains(int robots) {
  const int n = 2 * robots;
  Gains g;
  for_each_gain(g, [&](const GainInfo& info, auto& member) {
    if (info.per_formation_variable()) member = FormationVec::Constant(n, member(0));
  });
  // k1: 1 per shape variable, the paper's 5, 1, 1 for xc, yc, theta (docs/model.md §4.6).
  g.k1 = FormationVec::Ones(n);
  g.k1(n - 3) = 5.0;
  return g;
}

std::string formation_gain_size_problem(const Gains& gains, int formation_size) {
  std::string problem;
  for_each_gain(gains, [&](const GainInfo& info, const auto& member) {
    if (!problem.empty() || !info.per_formation_variable() || member.size() == formation_size)
      return;
    std::ostringstream os;
    os << info.name << ": expected " << formation_size << " values (2N = " << formation_size
       << " for " << formation_size / 2 << " robots), got " << member.size();
    problem = os.str();
  });
  return problem;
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
  if (config.formation == FormationModel::kTriangle && config.robots != 3)
    throw InputError("initial: the triangle's variables (d1, d2, beta) need 3 robots, got " +
                     std::to_string(config.robots) + " (reference.shape gives N robots)");
  if (config.robots < 2 || config.robots > kMaxRobots)
    throw InputError("initial: expected 2 to " + std::to_string(kMaxRobots) + " robots, got " +
                     std::to_string(config.robots));
  if (const std::string bad = formation_gain_size_problem(config.gains, 2 * config.robots);
      !bad.empty())
    throw InputError("controller.gains." + bad);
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
