// Integration of the velocity dynamics of docs/model.md §1 over the intervals of a log,
// written over the scalar type so that Ceres differentiates the very code that
// generates the predictions (output-error identification) and `formtune excite`
// makes logs with it (at a finer step).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "formtune/models/robot.hpp"

namespace formtune::identification {

/// Number of equal RK4 substeps for a log interval of length dt_s with at most
/// max_step_s per substep (at least one).
inline int substep_count(double dt_s, double max_step_s) {
  return std::max(1, static_cast<int>(std::ceil(dt_s / max_step_s - 1e-9)));
}

/// Advances (u, w) over one interval of length dt_s under the held commands
/// (u_ref, w_ref) with `substeps` classical RK4 steps of the dynamics
///   udot = ( phi3 w^2 - phi4 u + u_ref) / phi1,
///   wdot = (-phi5 u w - phi6 w + w_ref) / phi2        (docs/model.md §1).
/// T is the state scalar, P the parameter scalar (double or ceres::Jet), D the
/// interval's (double, or a Jet where the interval ends at a delayed command
/// change whose dead time is estimated).
template <typename T, typename P, typename D = double>
VelocityT<T> rk4_interval(const PhiT<P>& phi, VelocityT<T> x, double u_ref, double w_ref,
                          const D& dt_s, int substeps) {
  const D h = dt_s / double(substeps);
  const T ur(u_ref), wr(w_ref);
  for (int i = 0; i < substeps; ++i) {
    const VelocityT<T> k1 = velocity_dynamics<T, P>(phi, x(0), x(1), ur, wr);
    const VelocityT<T> x2 = x + (0.5 * h) * k1;
    const VelocityT<T> k2 = velocity_dynamics<T, P>(phi, x2(0), x2(1), ur, wr);
    const VelocityT<T> x3 = x + (0.5 * h) * k2;
    const VelocityT<T> k3 = velocity_dynamics<T, P>(phi, x3(0), x3(1), ur, wr);
    const VelocityT<T> x4 = x + h * k3;
    const VelocityT<T> k4 = velocity_dynamics<T, P>(phi, x4(0), x4(1), ur, wr);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

}  // namespace formtune::identification
