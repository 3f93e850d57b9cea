// Desired formation q_d(t) with its analytic first and second derivatives
// (docs/model.md §3). No numeric differentiation anywhere.
#pragma once

#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "formtune/models/formation.hpp"
#include "formtune/models/virtual_structure.hpp"
#include "formtune/models/waypoint_path.hpp"

namespace formtune {

enum class PathType { kCircle, kLemniscate, kLine, kWaypoints };

/// The reference of a scenario (docs/model.md §3, the `reference` keys).
struct ReferenceSpec {
  PathType type = PathType::kCircle;
  double center_x_m = 1.0;
  double center_y_m = 1.0;
  double radius_m = 10.0;
  double rate_rad_per_s = 0.01;
  /// type line (docs/model.md §3.5): from (line_x0_m, line_y0_m) along the
  /// unit vector (line_ux, line_uy) at line_speed_m_per_s.
  double line_x0_m = 0.0;
  double line_y0_m = 0.0;
  double line_ux = 1.0;
  double line_uy = 0.0;
  double line_speed_m_per_s = 0.1;
  /// type waypoints (docs/model.md §3.7): the fitted path (immutable, so
  /// copies of a scenario share it), where its rows came from (the file's
  /// path as read, i.e. relative to the scenario's directory, or "" for rows
  /// given inline) and, when the
  /// times were made from the arc length, the speed [m/s] (0 otherwise).
  std::shared_ptr<const WaypointPath> waypoints;
  std::string waypoints_file;
  double waypoints_speed_m_per_s = 0.0;
  double d1_m = 2.0;
  double d2_m = 2.0;
  double beta_rad = std::numbers::pi / 3.0;
  /// reference.shape (docs/model.md §3.6, §3.8): the virtual structure's
  /// shape and its changes (immutable, shared by copies), or null for the
  /// triangle's d1, d2, beta.
  std::shared_ptr<const FormationShapes> shape;
  /// theta_d = atan2(xcd', ycd'); otherwise theta_const_rad, or with a
  /// waypoint path that has a theta column, that column.
  bool theta_tangent = true;
  double theta_const_rad = 0.0;
};

/// q_d, qdot_d and qddot_d at one time, for the formation size D (the
/// triangle's 6, or 2N: models/virtual_structure.hpp).
template <int D = kTriangle>
struct ReferenceSampleT {
  using Vec = QVecT<double, D>;
  ReferenceSampleT() = default;
  explicit ReferenceSampleT(int size)
      : q_d(zero_vector<Vec>(size)),
        qdot_d(zero_vector<Vec>(size)),
        qddot_d(zero_vector<Vec>(size)) {}
  Vec q_d = zero_vector<Vec>(D);
  Vec qdot_d = zero_vector<Vec>(D);
  Vec qddot_d = zero_vector<Vec>(D);
};
using ReferenceSample = ReferenceSampleT<>;
using ReferenceSampleN = ReferenceSampleT<kAnyFormation>;

/// circle:     xcd = cx + R cos(rate t), ycd = cy + R sin(rate t)
/// lemniscate: xcd = cx + R sin(rate t), ycd = cy + R sin(rate t) cos(rate t)
///                                           = cy + (R/2) sin(2 rate t)
/// line:       xcd = x0 + v t ux,         ycd = y0 + v t uy   (|u| = 1)
/// waypoints:  the quintic spline of docs/model.md §3.7
inline PathDerivatives centroid_path(const ReferenceSpec& ref, double t_s) {
  if (ref.type == PathType::kWaypoints) return ref.waypoints->derivatives(t_s);
  const double R = ref.radius_m, w = ref.rate_rad_per_s;
  PathDerivatives p{};
  if (ref.type == PathType::kLine) {
    const double v = ref.line_speed_m_per_s;
    p.x[0] = ref.line_x0_m + v * t_s * ref.line_ux;
    p.x[1] = v * ref.line_ux;
    p.y[0] = ref.line_y0_m + v * t_s * ref.line_uy;
    p.y[1] = v * ref.line_uy;
    return p;  // the second and third derivatives are 0
  }
  if (ref.type == PathType::kCircle) {
    const double c = std::cos(w * t_s), s = std::sin(w * t_s);
    p.x[0] = ref.center_x_m + R * c;
    p.x[1] = -R * w * s;
    p.x[2] = -R * w * w * c;
    p.x[3] = R * w * w * w * s;
    p.y[0] = ref.center_y_m + R * s;
    p.y[1] = R * w * c;
    p.y[2] = -R * w * w * s;
    p.y[3] = -R * w * w * w * c;
  } else {
    const double c = std::cos(w * t_s), s = std::sin(w * t_s);
    const double c2 = std::cos(2.0 * w * t_s), s2 = std::sin(2.0 * w * t_s);
    p.x[0] = ref.center_x_m + R * s;
    p.x[1] = R * w * c;
    p.x[2] = -R * w * w * s;
    p.x[3] = -R * w * w * w * c;
    const double half = 0.5 * R, w2 = 2.0 * w;
    p.y[0] = ref.center_y_m + half * s2;
    p.y[1] = half * w2 * c2;
    p.y[2] = -half * w2 * w2 * s2;
    p.y[3] = -half * w2 * w2 * w2 * c2;
  }
  return p;
}

/// Where theta_d comes from at a time (docs/model.md §3.4, §3.7): a waypoint
/// path's theta column, the path's tangent, the tangent held where a
/// waypoint path is slower than kStillSpeed_m_per_s, or the constant. The
/// analytic paths never stop (a line's speed and a circle's rate are
/// non-zero; the lemniscate's x' and y' have no common zero).
enum class HeadingSource { kColumn, kTangent, kHeld, kConstant };

/// The heading's source at a time whose centroid derivatives are `p`: the
/// one rule evaluate_reference and the sampled metrics' formation error use.
inline HeadingSource heading_source(const ReferenceSpec& ref, const PathDerivatives& p) {
  if (ref.type == PathType::kWaypoints && ref.waypoints->has_theta()) return HeadingSource::kColumn;
  if (!ref.theta_tangent) return HeadingSource::kConstant;
  if (ref.type == PathType::kWaypoints && std::hypot(p.x[1], p.y[1]) < kStillSpeed_m_per_s)
    return HeadingSource::kHeld;
  return HeadingSource::kTangent;
}

/// theta_d at t when its source is not the tangent (whose value the callers
/// compute with its derivatives, or as one atan2 of an angle difference).
inline double heading_value(const ReferenceSpec& ref, HeadingSource source, double t_s) {
  switch (source) {
    case HeadingSource::kColumn: return ref.waypoints->heading(t_s).theta[0];
    case HeadingSource::kHeld: return ref.waypoints->held_heading(t_s);
    default: return ref.theta_const_rad;
  }
}

/// The heading theta_h(t) and its first two derivatives (docs/model.md §3.4,
/// §3.7): the theta column, the path's tangent, the held tangent or the
/// constant (heading_source). With the tangent, theta_h = atan2(x', y')
/// and, with N = y' x'' - x' y'', D = x'² + y'²:
///   theta_h'  = N / D,
///   theta_h'' = (N' D - N D') / D²,  N' = y' x''' - x' y''',  D' = 2 (x' x'' + y' y'').
inline std::array<double, 3> heading_derivatives(const ReferenceSpec& ref, const PathDerivatives& p,
                                                 double t_s) {
  const HeadingSource source = heading_source(ref, p);
  if (source == HeadingSource::kColumn) {
    const HeadingDerivatives h = ref.waypoints->heading(t_s);
    return {h.theta[0], h.theta[1], h.theta[2]};
  }
  if (source == HeadingSource::kTangent) {
    const double N = p.y[1] * p.x[2] - p.x[1] * p.y[2];
    const double D = p.x[1] * p.x[1] + p.y[1] * p.y[1];
    const double dN = p.y[1] * p.x[3] - p.x[1] * p.y[3];
    const double dD = 2.0 * (p.x[1] * p.x[2] + p.y[1] * p.y[2]);
    return {std::atan2(p.x[1], p.y[1]), N / D, (dN * D - N * dD) / (D * D)};
  }
  return {heading_value(ref, source, t_s), 0.0, 0.0};  // held or constant: derivatives 0
}

/// q_d(t), qdot_d(t), qddot_d(t) of docs/model.md §3 for the triangle: the
/// shape (d1d, d2d, betad) is constant; theta_d is the heading of
/// heading_derivatives (with the tangent, robot 1 leads).
inline ReferenceSample evaluate_reference(const ReferenceSpec& ref, double t_s) {
  const PathDerivatives p = centroid_path(ref, t_s);
  ReferenceSample r;
  r.q_d(kD1) = ref.d1_m;
  r.q_d(kD2) = ref.d2_m;
  r.q_d(kBeta) = ref.beta_rad;
  r.q_d(kXc) = p.x[0];
  r.q_d(kYc) = p.y[0];
  r.qdot_d(kXc) = p.x[1];
  r.qdot_d(kYc) = p.y[1];
  r.qddot_d(kXc) = p.x[2];
  r.qddot_d(kYc) = p.y[2];
  const std::array<double, 3> theta = heading_derivatives(ref, p, t_s);
  r.q_d(kTheta) = theta[0];
  r.qdot_d(kTheta) = theta[1];
  r.qddot_d(kTheta) = theta[2];
  return r;
}

/// The virtual structure's q_d(t), qdot_d(t), qddot_d(t) (docs/model.md
/// §3.6, §3.8) into `r`, sized 2N by the caller (allocates nothing): the
/// centroid from the path, theta_d = theta_h + delta with theta_h the
/// heading of heading_derivatives, the shape variables from Pb(t).
/// `shape_scratch` is the caller's ShapeAtTime for N robots.
inline void evaluate_reference(const ReferenceSpec& ref, double t_s, ReferenceSampleN& r,
                               ShapeAtTime& shape_scratch) {
  const PathDerivatives p = centroid_path(ref, t_s);
  shape_at(*ref.shape, t_s, shape_scratch);
  const std::array<double, 3> delta = shape_q(shape_scratch, r.q_d, r.qdot_d, r.qddot_d);
  const std::array<double, 3> heading = heading_derivatives(ref, p, t_s);
  const ClusterLayout L{ref.shape->robots()};
  r.q_d(L.xc()) = p.x[0];
  r.q_d(L.yc()) = p.y[0];
  r.qdot_d(L.xc()) = p.x[1];
  r.qdot_d(L.yc()) = p.y[1];
  r.qddot_d(L.xc()) = p.x[2];
  r.qddot_d(L.yc()) = p.y[2];
  r.q_d(L.theta()) = heading[0] + delta[0];
  r.qdot_d(L.theta()) = heading[1] + delta[1];
  r.qddot_d(L.theta()) = heading[2] + delta[2];
}

/// The same, returning its own sample (fixed storage: nothing allocates).
inline ReferenceSampleN evaluate_reference_n(const ReferenceSpec& ref, double t_s) {
  const int robots = ref.shape->robots();
  ReferenceSampleN r(2 * robots);
  ShapeAtTime scratch(robots);
  evaluate_reference(ref, t_s, r, scratch);
  return r;
}

/// The reference at t in the variables of formation size D: the
/// triangle's (evaluate_reference) or the virtual structure's
/// (evaluate_reference_n).
template <int D>
ReferenceSampleT<D> reference_sample(const ReferenceSpec& ref, double t_s) {
  if constexpr (D == kTriangle)
    return evaluate_reference(ref, t_s);
  else
    return evaluate_reference_n(ref, t_s);
}

/// `ref` with its centroid path replaced by the waypoint path through its
/// own points at `times` (docs/model.md §3.7), and with `theta` (of times'
/// length) as the theta column when given: how a closed-form path is
/// compared with its sampled self. Throws InputError as WaypointPath.
inline ReferenceSpec sampled_as_waypoints(const ReferenceSpec& ref,
                                          const std::vector<double>& times,
                                          const std::vector<double>* theta = nullptr) {
  std::vector<double> x, y;
  x.reserve(times.size());
  y.reserve(times.size());
  for (const double t : times) {
    const PathDerivatives p = centroid_path(ref, t);
    x.push_back(p.x[0]);
    y.push_back(p.y[0]);
  }
  ReferenceSpec out = ref;
  out.type = PathType::kWaypoints;
  out.waypoints = theta ? std::make_shared<const WaypointPath>(times, x, y, *theta)
                        : std::make_shared<const WaypointPath>(times, x, y);
  out.waypoints_file.clear();
  out.waypoints_speed_m_per_s = 0.0;
  if (theta) out.theta_tangent = false;
  return out;
}

}  // namespace formtune
