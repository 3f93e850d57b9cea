// The continuous-mode control step (docs/model.md §5.1): the cascade with the
// exact time derivative of the outer law along the closed-loop flow, by
// forward-mode AD on a one-direction dual number (ceres::Jet, used only in
// the .cpp, so this header needs Eigen only). The robot-side sampled
// controller does not need it (formtune/controllers/sampled_controller.hpp).
#pragma once

#include "formtune/controllers/cascade.hpp"

namespace formtune {

/// U_c and its exact time derivative along the closed-loop flow (hdot = J_R U_r,
/// psidot = w, zdot_F = q~, and qdot_d, qddot_d from the reference), by
/// forward-mode AD of CascadeController::outer_closed_form; then the inner
/// law with that Udot_c and the given z_V, and saturation. On a degenerate
/// formation (docs/model.md §2.5) out.degeneracy says which and U_ref is not
/// computed. Allocates nothing.
void step_continuous(const CascadeController& controller, const FormationState& x, const Vec6& z_F,
                     const Vec6& z_V, const ReferenceSample& ref, ControlOutput& out);
/// The same for N robots in the virtual structure (docs/model.md §2.7).
void step_continuous(const CascadeController& controller, const FormationStateN& x,
                     const FormationVec& z_F, const FormationVec& z_V, const ReferenceSampleN& ref,
                     ControlOutputN& out);

}  // namespace formtune
