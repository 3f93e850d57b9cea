// Cluster-space formation variables of three robots (docs/model.md §2; paper eqs.
// (2)–(4); Kitts & Mas 2009, the paper's reference [19]).
//
//   h = [x1 y1 x2 y2 x3 y3]     points of interest
//   U = [u1 w1 u2 w2 u3 w3]     robot velocities
//   q = [d1 d2 beta xc yc theta]
//
// Templated on the scalar so the outer law can be differentiated along the
// closed-loop flow with forward-mode AD (ceres::Jet).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace formtune {

template <typename T>
using Vec6T = Eigen::Matrix<T, 6, 1>;
template <typename T>
using Mat6T = Eigen::Matrix<T, 6, 6>;
using Vec6 = Vec6T<double>;
using Mat6 = Mat6T<double>;

/// The most robots one formation may have (the N-robot cluster space of
/// docs/model.md §2.7): its vectors live in fixed storage of this bound, so
/// that a control step and a right-hand side allocate nothing whatever N.
/// Robotarium runs up to 50 robots, Crazyswarm 49.
inline constexpr int kMaxRobots = 128;
inline constexpr int kMaxFormationSize = 2 * kMaxRobots;

/// The formation size D a law is compiled for: 6, the paper's triangle
/// (q = [d1 d2 beta xc yc theta], this file), or kAnyFormation, the virtual
/// structure of any N <= kMaxRobots robots (q of 2N values,
/// models/virtual_structure.hpp), sized at run time.
inline constexpr int kTriangle = 6;
inline constexpr int kAnyFormation = Eigen::Dynamic;

/// A vector over q (or h, U: 2 values per robot) of the formation size D.
template <typename T, int D = kTriangle>
using QVecT = Eigen::Matrix<T, D, 1, 0, D == Eigen::Dynamic ? kMaxFormationSize : D, 1>;
/// One value per robot (the headings psi).
template <typename T, int D = kTriangle>
using RobotVecT = Eigen::Matrix<T, D == Eigen::Dynamic ? Eigen::Dynamic : D / 2, 1, 0,
                                D == Eigen::Dynamic ? kMaxRobots : D / 2, 1>;
/// A formation-size vector whose size is known only at run time (at most
/// kMaxFormationSize): the formation gains, results.
using FormationVec = QVecT<double, kAnyFormation>;

/// A vector of `size` values left unset, for a caller that sets every one
/// (a fixed-size D keeps its uninitialized default).
template <typename V>
V sized_vector(int size) {
  if constexpr (V::SizeAtCompileTime == Eigen::Dynamic)
    return V(size < 0 ? 0 : size);
  else
    return V();
}

/// A zero vector of `size` values (the size is D's when D is fixed; a
/// negative size, D = kAnyFormation's default, gives an empty vector).
template <typename V>
V zero_vector(int size) {
  if constexpr (V::SizeAtCompileTime == Eigen::Dynamic)
    return V::Zero(size < 0 ? 0 : size);
  else
    return V::Zero();
}

/// Index of each formation variable in q (the paper's table columns).
enum FormationIndex : int { kD1 = 0, kD2 = 1, kBeta = 2, kXc = 3, kYc = 4, kTheta = 5 };
inline constexpr const char* kFormationNames[6] = {"d1", "d2", "beta", "xc", "yc", "theta"};

/// The plain value of a scalar (double, or the real part of a ceres::Jet,
/// also of a Jet whose parts are Jets: the gradient's nested dual numbers).
inline double scalar_value(double v) { return v; }
template <typename J>
double scalar_value(const J& v) {
  return scalar_value(v.a);
}

/// Wraps an angle to (-pi, pi]. Only the value is shifted (by a multiple of
/// 2 pi), so a Jet's derivative passes through unchanged.
template <typename T>
T wrap_angle(const T& angle_rad) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  const double k = std::ceil((scalar_value(angle_rad) - std::numbers::pi) / two_pi);
  return angle_rad - k * two_pi;
}

/// Forward kinematics q = f(h), docs/model.md §2:
///   xc, yc the centroid; theta = atan2(x1 - xc, y1 - yc) (from +y toward +x);
///   d1 = |r1 - r2|, d2 = |r1 - r3|;
///   beta = atan2(|cross(r2-r1, r3-r1)|, dot(r2-r1, r3-r1)) in (0, pi).
template <typename T>
Vec6T<T> formation_q(const Vec6T<T>& h) {
  using std::abs;
  using std::atan2;
  using std::sqrt;
  const T ax = h(2) - h(0), ay = h(3) - h(1);  // r2 - r1
  const T bx = h(4) - h(0), by = h(5) - h(1);  // r3 - r1
  Vec6T<T> q;
  q(kD1) = sqrt(ax * ax + ay * ay);
  q(kD2) = sqrt(bx * bx + by * by);
  q(kBeta) = atan2(abs(ax * by - ay * bx), ax * bx + ay * by);
  q(kXc) = (h(0) + h(2) + h(4)) / 3.0;
  q(kYc) = (h(1) + h(3) + h(5)) / 3.0;
  q(kTheta) = atan2(h(0) - q(kXc), h(1) - q(kYc));
  return q;
}

/// Analytic Jacobian J = dq/dh (6×6), docs/model.md §2, paper eq. (4): qdot = J hdot.
/// beta's row uses the sign of the cross product (the |·| of the forward map);
/// it is exact away from the collinear fold.
template <typename T>
Mat6T<T> formation_jacobian(const Vec6T<T>& h) {
  using std::sqrt;
  const T ax = h(2) - h(0), ay = h(3) - h(1);  // a = r2 - r1
  const T bx = h(4) - h(0), by = h(5) - h(1);  // b = r3 - r1
  const T d1 = sqrt(ax * ax + ay * ay);
  const T d2 = sqrt(bx * bx + by * by);
  Mat6T<T> J = Mat6T<T>::Zero();

  // d1 = |r1 - r2|: d d1 / d r1 = (r1 - r2)/d1 = -a/d1, d / d r2 = a/d1.
  J(kD1, 0) = -ax / d1;
  J(kD1, 1) = -ay / d1;
  J(kD1, 2) = ax / d1;
  J(kD1, 3) = ay / d1;
  // d2 = |r1 - r3|.
  J(kD2, 0) = -bx / d2;
  J(kD2, 1) = -by / d2;
  J(kD2, 4) = bx / d2;
  J(kD2, 5) = by / d2;

  // beta = atan2(sgn * cr, p), cr = ax by - ay bx, p = a·b, cr² + p² = |a|²|b|².
  //   d beta = sgn (p d cr - cr d p) / (|a|² |b|²).
  const T cr = ax * by - ay * bx;
  const T p = ax * bx + ay * by;
  const double sgn = scalar_value(cr) >= 0.0 ? 1.0 : -1.0;
  const T inv = sgn / (d1 * d1 * d2 * d2);
  // d cr/da = (by, -bx), d p/da = (bx, by); d cr/db = (-ay, ax), d p/db = (ax, ay).
  const T dbeta_dax = inv * (p * by - cr * bx);
  const T dbeta_day = inv * (-p * bx - cr * by);
  const T dbeta_dbx = inv * (-p * ay - cr * ax);
  const T dbeta_dby = inv * (p * ax - cr * ay);
  J(kBeta, 0) = -(dbeta_dax + dbeta_dbx);
  J(kBeta, 1) = -(dbeta_day + dbeta_dby);
  J(kBeta, 2) = dbeta_dax;
  J(kBeta, 3) = dbeta_day;
  J(kBeta, 4) = dbeta_dbx;
  J(kBeta, 5) = dbeta_dby;

  // Centroid.
  for (int i = 0; i < 3; ++i) {
    J(kXc, 2 * i) = T(1.0 / 3.0);
    J(kYc, 2 * i + 1) = T(1.0 / 3.0);
  }

  // theta = atan2(X, Y), X = x1 - xc = (2 x1 - x2 - x3)/3, Y likewise:
  //   d theta = (Y dX - X dY) / (X² + Y²).
  const T X = (2.0 * h(0) - h(2) - h(4)) / 3.0;
  const T Y = (2.0 * h(1) - h(3) - h(5)) / 3.0;
  const T r2 = X * X + Y * Y;
  const T dth_dX = Y / r2, dth_dY = -X / r2;
  const double w[3] = {2.0 / 3.0, -1.0 / 3.0, -1.0 / 3.0};
  for (int i = 0; i < 3; ++i) {
    J(kTheta, 2 * i) = dth_dX * w[i];
    J(kTheta, 2 * i + 1) = dth_dY * w[i];
  }
  return J;
}

/// hdot = J_R(psi) U, docs/model.md §2: J_R = blkdiag([cos psi_i, -a sin psi_i; sin psi_i, a cos
/// psi_i]), for the robots of psi (3, or N).
template <typename T, int D>
QVecT<T, D> robot_point_velocities(const RobotVecT<T, D>& psi, const QVecT<T, D>& U, double a_m) {
  using std::cos;
  using std::sin;
  QVecT<T, D> hdot = zero_vector<QVecT<T, D>>(static_cast<int>(U.size()));
  for (int i = 0; i < psi.size(); ++i) {
    const T c = cos(psi(i)), s = sin(psi(i));
    hdot(2 * i) = c * U(2 * i) - a_m * s * U(2 * i + 1);
    hdot(2 * i + 1) = s * U(2 * i) + a_m * c * U(2 * i + 1);
  }
  return hdot;
}

/// U = J_R(psi)^-1 hdot, using the closed-form inverse of each 2×2 block
/// (det = a): [cos, sin; -sin/a, cos/a].
template <typename T, int D>
QVecT<T, D> robot_velocities_from_points(const RobotVecT<T, D>& psi, const QVecT<T, D>& hdot,
                                         double a_m) {
  using std::cos;
  using std::sin;
  QVecT<T, D> U = zero_vector<QVecT<T, D>>(static_cast<int>(hdot.size()));
  for (int i = 0; i < psi.size(); ++i) {
    const T c = cos(psi(i)), s = sin(psi(i));
    U(2 * i) = c * hdot(2 * i) + s * hdot(2 * i + 1);
    U(2 * i + 1) = (-s * hdot(2 * i) + c * hdot(2 * i + 1)) / a_m;
  }
  return U;
}

/// Inverse kinematics h = f^-1(q), docs/model.md §2 (robots counter-clockwise
/// r1 → r2 → r3; exact for any d1, d2). With S = sqrt(d1² + d2² + 2 d1 d2 cos beta),
/// g2 = atan2(d2 sin beta, d1 + d2 cos beta), g3 = beta - g2.
template <typename T>
Vec6T<T> formation_inverse(const Vec6T<T>& q) {
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T d1 = q(kD1), d2 = q(kD2), beta = q(kBeta), theta = q(kTheta);
  const T S = sqrt(d1 * d1 + d2 * d2 + 2.0 * d1 * d2 * cos(beta));
  const T g2 = atan2(d2 * sin(beta), d1 + d2 * cos(beta));
  const T g3 = beta - g2;
  Vec6T<T> h;
  h(0) = q(kXc) + S / 3.0 * sin(theta);
  h(1) = q(kYc) + S / 3.0 * cos(theta);
  h(2) = h(0) - d1 * sin(theta + g2);
  h(3) = h(1) - d1 * cos(theta + g2);
  h(4) = h(0) - d2 * sin(theta - g3);
  h(5) = h(1) - d2 * cos(theta - g3);
  return h;
}

/// Why a formation cannot be controlled (docs/model.md §2, "Degenerate formation").
enum class FormationDegeneracy {
  kNone,
  kCollinear,         ///< sin(beta) < 1e-6
  kCoincident,        ///< d1, d2 or |r2 - r3| < 1e-6 m
  kLeaderAtCentroid,  ///< |r1 - centroid| < 1e-6 m: theta undefined
  kSingularJacobian,  ///< the linear solve of J J_R is numerically singular
};

inline const char* describe(FormationDegeneracy d) {
  switch (d) {
    case FormationDegeneracy::kNone: return "none";
    case FormationDegeneracy::kCollinear: return "collinear robots (sin(beta) < 1e-6)";
    case FormationDegeneracy::kCoincident:
      return "coincident robots (d1, d2 or |r2 - r3| < 1e-6 m)";
    case FormationDegeneracy::kLeaderAtCentroid:
      return "robot 1 at the centroid (|r1 - centroid| < 1e-6 m, theta undefined)";
    case FormationDegeneracy::kSingularJacobian:
      return "the formation Jacobian J J_R is numerically singular";
  }
  return "unknown";
}

/// The geometric checks of docs/model.md §2 on plain positions (the singular-solve
/// check is made where the solve happens).
inline FormationDegeneracy check_formation(const Vec6& h) {
  constexpr double tol = 1e-6;
  const double ax = h(2) - h(0), ay = h(3) - h(1);
  const double bx = h(4) - h(0), by = h(5) - h(1);
  const double d1 = std::hypot(ax, ay), d2 = std::hypot(bx, by);
  const double d3 = std::hypot(h(4) - h(2), h(5) - h(3));
  if (d1 < tol || d2 < tol || d3 < tol) return FormationDegeneracy::kCoincident;
  const double sin_beta = std::abs(ax * by - ay * bx) / (d1 * d2);
  if (sin_beta < tol) return FormationDegeneracy::kCollinear;
  const double X = (2.0 * h(0) - h(2) - h(4)) / 3.0, Y = (2.0 * h(1) - h(3) - h(5)) / 3.0;
  if (std::hypot(X, Y) < tol) return FormationDegeneracy::kLeaderAtCentroid;
  return FormationDegeneracy::kNone;
}

}  // namespace formtune
