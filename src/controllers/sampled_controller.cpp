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
  state_ = SampledLawState<double>{};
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
  ControlOutput& out = out_;
  if (!sampled_law_step<double>(cascade_, cascade_.config().gains, sample_time_s_, x, ref, state_,
                                out)) {
    // A non-finite position or reference also fails the formation's checks
    // (NaN compares as degenerate): it is the documented non-finite case,
    // told apart here, off the hot path.
    const bool finite = x.h.allFinite() && x.psi.allFinite() && x.U.allFinite() &&
                        ref.q_d.allFinite() && ref.qdot_d.allFinite() && ref.qddot_d.allFinite();
    status_ = finite ? Status::kDegenerateFormation : Status::kNonFiniteCommand;
    out.U_ref.setZero();
    return out;
  }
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
