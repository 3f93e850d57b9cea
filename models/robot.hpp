// Unicycle robot with a point of interest ahead of the axle, and its
// velocity-input dynamic model (docs/model.md §1; paper eq. (1) and reference [18]).
//
// Written once on the scalar type T so that the simulator runs it in double
// and Ceres differentiates the very same code (identification) with Jets.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>

namespace formtune {

/// The six dynamic parameters phi = [phi1 .. phi6] of docs/model.md §1.
/// Units: phi1, phi2 [s]; phi3 [s·m/rad²]; phi4, phi6 [–]; phi5 [s/m].
template <typename T>
using PhiT = Eigen::Matrix<T, 6, 1>;
using Phi = PhiT<double>;

/// Pose and velocities of one robot: (x, y, psi, u, w).
/// (x, y) is the point of interest at distance a ahead of the wheel axle [m],
/// psi the heading [rad] (not wrapped), u the linear [m/s] and w the angular
/// [rad/s] velocity.
template <typename T>
using RobotStateT = Eigen::Matrix<T, 5, 1>;
using RobotState = RobotStateT<double>;

/// Velocity pair (u, w) [m/s, rad/s].
template <typename T>
using VelocityT = Eigen::Matrix<T, 2, 1>;
using Velocity = VelocityT<double>;

/// Kinematics, paper eq. (1): derivative of (x, y, psi) from (u, w), given
/// cos psi and sin psi (the simulator computes those for the three robots in
/// one vector call, formtune/controllers/vector_math.hpp).
template <typename T>
Eigen::Matrix<T, 3, 1> unicycle_kinematics(const T& cos_psi, const T& sin_psi, const T& u,
                                           const T& w, double a_m) {
  Eigen::Matrix<T, 3, 1> d;
  d(0) = u * cos_psi - a_m * w * sin_psi;
  d(1) = u * sin_psi + a_m * w * cos_psi;
  d(2) = w;
  return d;
}

/// Velocity dynamics of docs/model.md §1 (Martins / De La Cruz & Carelli, the paper's
/// reference [18], with its sign of the phi3 term):
///   udot = ( phi3 w^2 - phi4 u + u_ref) / phi1
///   wdot = (-phi5 u w - phi6 w + w_ref) / phi2
/// The parameters may be of another scalar type than the state (e.g. Jet
/// parameters with double logged commands).
template <typename T, typename P>
VelocityT<T> velocity_dynamics(const PhiT<P>& phi, const T& u, const T& w, const T& u_ref,
                               const T& w_ref) {
  VelocityT<T> d;
  d(0) = (phi(2) * w * w - phi(3) * u + u_ref) / phi(0);
  d(1) = (-phi(4) * u * w - phi(5) * w + w_ref) / phi(1);
  return d;
}

/// Inertia matrix M = diag(phi1, phi2) of U_ref = M Udot + eta(U) (docs/model.md §1).
template <typename T>
VelocityT<T> inertia_diagonal(const PhiT<T>& phi) {
  return VelocityT<T>(phi(0), phi(1));
}

/// eta(U) = [-phi3 w^2 + phi4 u ; phi5 u w + phi6 w] of U_ref = M Udot + eta(U)
/// (docs/model.md §1; the paper's eq. (10) with [18]'s sign of phi3).
template <typename T>
VelocityT<T> eta_term(const PhiT<T>& phi, const T& u, const T& w) {
  return VelocityT<T>(-phi(2) * w * w + phi(3) * u, phi(4) * u * w + phi(5) * w);
}

/// Named parameter sets of docs/model.md §1.
namespace phi_sets {
/// The paper's values (Camino et al. 2024, Section 3.3, from [18]).
inline Phi paper() {
  Phi p;
  p << 0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865;
  return p;
}
/// Pioneer 3-DX with laser (Martins' MATLAB library help).
inline Phi pioneer3dx_laser() {
  Phi p;
  p << 0.2604, 0.2509, -0.000499, 0.9965, 0.00263, 1.0768;
  return p;
}
/// Pioneer 3-DX without laser.
inline Phi pioneer3dx() {
  Phi p;
  p << 0.5338, 0.2168, -0.0134, 0.9560, -0.0843, 1.0590;
  return p;
}
/// Pioneer 2 with onboard PC.
inline Phi pioneer2_pc() {
  Phi p;
  p << 0.3037, 0.2768, -0.0004018, 0.9835, 0.003818, 1.0725;
  return p;
}

/// The sets by their CLI spelling, in the order of docs/model.md §1.3.
struct Named {
  const char* name;
  Phi (*value)();
};
inline constexpr std::array<Named, 4> kNamed = {{{"paper", &paper},
                                                 {"pioneer3dx-laser", &pioneer3dx_laser},
                                                 {"pioneer3dx", &pioneer3dx},
                                                 {"pioneer2-pc", &pioneer2_pc}}};

/// "paper, pioneer3dx-laser, pioneer3dx, pioneer2-pc", for messages and help.
inline std::string names_text() {
  std::string text;
  for (const Named& n : kNamed) text += (text.empty() ? "" : ", ") + std::string(n.name);
  return text;
}
}  // namespace phi_sets

/// Parameter names in order, for messages and reports.
inline constexpr std::array<const char*, 6> kPhiNames = {"phi1", "phi2", "phi3",
                                                         "phi4", "phi5", "phi6"};

}  // namespace formtune
