#include "formtune/simulation/continuous_control.hpp"

#include "formtune/simulation/detail/continuous_control_ad.ipp"

namespace formtune {

void step_continuous(const CascadeController& controller, const FormationState& x, const Vec6& z_F,
                     const Vec6& z_V, const ReferenceSample& ref, ControlOutput& out) {
  detail::step_continuous_t<double>(controller, controller.config().gains, x, z_F, z_V, ref, out);
}

void step_continuous(const CascadeController& controller, const FormationStateN& x,
                     const FormationVec& z_F, const FormationVec& z_V, const ReferenceSampleN& ref,
                     ControlOutputN& out) {
  detail::step_continuous_t<double>(controller, controller.config().gains, x, z_F, z_V, ref, out);
}

}  // namespace formtune
