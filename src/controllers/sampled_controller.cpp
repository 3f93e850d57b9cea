#include "formtune/controllers/sampled_controller.hpp"

#include <cmath>

#include "formtune/models/errors.hpp"

namespace formtune {

FormationState formation_state(const std::array<RobotState, 3>& robots) {
  FormationState x;
  for (int i = 0; i < 3; ++i) {
    x.h(2 * i) = robots[i](0);
    x.h(2 * i + 1) = robots[i](1);
    x.psi(i) = robots[i](2);
    x.U(2 * i) = robots[i](3);
    x.U(2 * i + 1) = robots[i](4);
  }
  return x;
}

SampledController::SampledController(const CascadeConfig& config, double sample_time_s)
    : cascade_(config), sample_time_s_(sample_time_s) {
  if (!(std::isfinite(sample_time_s) && sample_time_s > 0.0))
    throw InputError("sample_time: expected a number > 0, got " + std::to_string(sample_time_s));
}

void SampledController::reset() {
  z_F_.setZero();
  z_V_.setZero();
  U_c_previous_.setZero();
  U_excess_previous_.setZero();
  samples_ = 0;
  last_time_s_ = 0.0;
  status_ = Status::kOk;
  out_ = ControlOutput{};
}

const ControlOutput& SampledController::step(double t_k_s, const std::array<RobotState, 3>& robots,
                                             const ReferenceSample& ref) {
  return step(t_k_s, formation_state(robots), ref);
}

const ControlOutput& SampledController::step(double t_k_s, const FormationState& x,
                                             const ReferenceSample& ref) {
  if (status_ != Status::kOk) return out_;  // latched until reset()
  last_time_s_ = t_k_s;
  const double Ts = sample_time_s_;
  ControlOutput& out = out_;
  // Anti-windup (docs/model.md §1.4) decides on the command held since the
  // last sample: while it is clamped, the integrators it names take no step.
  const bool hold_z_F = cascade_.holds_z_F(U_excess_previous_);
  // The outer law reads z_F,k = z_F,k-1 + Ts e_k, formed from the e_k it
  // computes (held: z_F,k = z_F,k-1).
  cascade_.outer_sampled(x, z_F_, hold_z_F ? 0.0 : Ts, ref, out);
  if (!hold_z_F) z_F_ += Ts * out.q_error;
  out.z_F_held = hold_z_F;
  if (out.degeneracy != FormationDegeneracy::kNone) {
    status_ = Status::kDegenerateFormation;
    out.U_ref.setZero();
    return out;
  }
  out.Udot_c = samples_ == 0 ? Vec6::Zero() : Vec6((out.U_c - U_c_previous_) / Ts);
  U_c_previous_ = out.U_c;
  if (!cascade_.config().anti_windup) {
    z_V_ += Ts * (out.U_c - x.U);  // z_V,k = z_V,k-1 + Ts (U_c,k - U_r,k)
  } else {
    for (int k = 0; k < 6; ++k) {
      const double p_error = out.U_c(k) - x.U(k);
      if (!cascade_.holds_z_V(U_excess_previous_, k, p_error)) z_V_(k) += Ts * p_error;
    }
  }
  out.U_ref = cascade_.inner(out.U_c, out.Udot_c, x.U, z_V_, &out.U_excess);
  U_excess_previous_ = out.U_excess;
  ++samples_;
  if (!out.U_ref.allFinite()) {
    status_ = Status::kNonFiniteCommand;
    out.U_ref.setZero();
  }
  return out;
}

std::string SampledController::failure_reason() const {
  switch (status_) {
    case Status::kOk: return {};
    case Status::kDegenerateFormation:
      return std::string("degenerate formation: ") + describe(out_.degeneracy);
    case Status::kNonFiniteCommand: return "non-finite command";
  }
  return {};
}

}  // namespace formtune
