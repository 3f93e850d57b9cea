// The virtual-structure cluster space of N >= 2 robots (docs/model.md §2.7):
// the formation variables of a scenario with `reference.shape`.
//
//   h = [x1 y1 … xN yN]                       points of interest (2N)
//   q = [rho1, bx2, by2, …, bx{N-1}, by{N-1}, xc, yc, theta]      (2N)
//
// with c = (xc, yc) the centroid, theta = atan2(X, Y) for (X, Y) = r1 - c
// (from +y toward +x, as the triangle's theta), e_f = (sin theta, cos theta)
// toward robot 1, e_r = (cos theta, -sin theta) to its right, and
// b_i = ((r_i - c)·e_r, (r_i - c)·e_f) robot i's body coordinates; b_1 =
// (0, rho1) and b_N = -sum_{i<N} b_i are implied.
//
// Every map here is explicit: the forward map, its inverse, the Jacobian
// applied to a velocity (qdot = J hdot) and its inverse applied (hdot =
// J^-1 qdot) cost O(N) and need no linear solve, which is what lets an
// N-robot step scale linearly. Templated on the scalar (double, ceres::Jet)
// like formation.hpp; the vectors are Eigen::Ref so that a caller with
// preallocated buffers allocates nothing.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "formtune/models/formation.hpp"
#include "formtune/models/number_text.hpp"

namespace formtune {

template <typename T>
using VecXT = Eigen::Matrix<T, Eigen::Dynamic, 1>;
using VecX = VecXT<double>;

/// Where each variable sits in q for N robots (docs/model.md §2.7).
struct ClusterLayout {
  int robots = 3;  ///< N >= 2

  int size() const { return 2 * robots; }
  static constexpr int rho1() { return 0; }
  /// Robot k's body coordinates, k = 1 … N-2 (0-based: robot k + 1).
  static constexpr int bx(int k) { return 2 * k - 1; }
  static constexpr int by(int k) { return 2 * k; }
  int xc() const { return 2 * robots - 3; }
  int yc() const { return 2 * robots - 2; }
  int theta() const { return 2 * robots - 1; }
};

/// The names of q's variables, in order: "rho1", "bx2", "by2", …, "xc", "yc", "theta".
inline std::vector<std::string> cluster_variable_names(int robots) {
  std::vector<std::string> names{"rho1"};
  for (int i = 2; i < robots; ++i) {
    names.push_back("bx" + std::to_string(i));
    names.push_back("by" + std::to_string(i));
  }
  names.insert(names.end(), {"xc", "yc", "theta"});
  return names;
}

/// rho1 below this [m]: theta is undefined (status degenerate_formation).
inline constexpr double kMinLeaderRadius = 1e-6;

/// Forward map q = f(h) for N = h.size() / 2 robots.
template <typename T>
void cluster_q(const Eigen::Ref<const VecXT<T>>& h, Eigen::Ref<VecXT<T>> q) {
  using std::atan2;
  using std::sqrt;
  const int n = static_cast<int>(h.size()) / 2;
  const ClusterLayout L{n};
  T cx(0.0), cy(0.0);
  for (int i = 0; i < n; ++i) {
    cx += h(2 * i);
    cy += h(2 * i + 1);
  }
  cx /= double(n);
  cy /= double(n);
  const T X = h(0) - cx, Y = h(1) - cy;
  const T rho = sqrt(X * X + Y * Y);
  // e_f = (X, Y) / rho, e_r = (Y, -X) / rho: no trigonometry, exact.
  const T fx = X / rho, fy = Y / rho;
  q(ClusterLayout::rho1()) = rho;
  for (int k = 1; k < n - 1; ++k) {
    const T dx = h(2 * k) - cx, dy = h(2 * k + 1) - cy;
    q(ClusterLayout::bx(k)) = dx * fy - dy * fx;  // (r - c)·e_r
    q(ClusterLayout::by(k)) = dx * fx + dy * fy;  // (r - c)·e_f
  }
  q(L.xc()) = cx;
  q(L.yc()) = cy;
  q(L.theta()) = atan2(X, Y);
}

/// Body coordinates (bx, by) of robot k (0-based) in q, the implied ones included.
template <typename T>
std::pair<T, T> cluster_body(const Eigen::Ref<const VecXT<T>>& q, int k) {
  const int n = static_cast<int>(q.size()) / 2;
  if (k == 0) return {T(0.0), q(ClusterLayout::rho1())};
  if (k < n - 1) return {q(ClusterLayout::bx(k)), q(ClusterLayout::by(k))};
  // b_N = -sum_{i<N} b_i (the body coordinates are about the centroid).
  T bx(0.0), by = -q(ClusterLayout::rho1());
  for (int i = 1; i < n - 1; ++i) {
    bx -= q(ClusterLayout::bx(i));
    by -= q(ClusterLayout::by(i));
  }
  return {bx, by};
}

/// Inverse map h = f^-1(q): r_i = c + bx_i e_r + by_i e_f.
template <typename T>
void cluster_inverse(const Eigen::Ref<const VecXT<T>>& q, Eigen::Ref<VecXT<T>> h) {
  using std::cos;
  using std::sin;
  const int n = static_cast<int>(q.size()) / 2;
  const ClusterLayout L{n};
  const T s = sin(q(L.theta())), c = cos(q(L.theta()));
  // e_f = (s, c), e_r = (c, -s).
  for (int k = 0; k < n; ++k) {
    const auto [bx, by] = cluster_body<T>(q, k);
    h(2 * k) = q(L.xc()) + bx * c + by * s;
    h(2 * k + 1) = q(L.yc()) - bx * s + by * c;
  }
}

/// qdot = J(h) hdot, J = dq/dh (docs/model.md §2.7):
///   cdot = mean rdot_i, thetadot = (Y Xdot - X Ydot) / rho1², rho1dot = (X Xdot + Y Ydot) / rho1,
///   bxdot_i = (rdot_i - cdot)·e_r - thetadot by_i, bydot_i = (rdot_i - cdot)·e_f + thetadot bx_i.
template <typename T>
void cluster_velocity(const Eigen::Ref<const VecXT<T>>& h, const Eigen::Ref<const VecXT<T>>& hdot,
                      Eigen::Ref<VecXT<T>> qdot) {
  using std::sqrt;
  const int n = static_cast<int>(h.size()) / 2;
  const ClusterLayout L{n};
  T cx(0.0), cy(0.0), vx(0.0), vy(0.0);
  for (int i = 0; i < n; ++i) {
    cx += h(2 * i);
    cy += h(2 * i + 1);
    vx += hdot(2 * i);
    vy += hdot(2 * i + 1);
  }
  cx /= double(n);
  cy /= double(n);
  vx /= double(n);
  vy /= double(n);
  const T X = h(0) - cx, Y = h(1) - cy;
  const T Xd = hdot(0) - vx, Yd = hdot(1) - vy;
  const T rho2 = X * X + Y * Y, rho = sqrt(rho2);
  const T fx = X / rho, fy = Y / rho;
  const T thetadot = (Y * Xd - X * Yd) / rho2;
  qdot(ClusterLayout::rho1()) = (X * Xd + Y * Yd) / rho;
  for (int k = 1; k < n - 1; ++k) {
    const T dx = h(2 * k) - cx, dy = h(2 * k + 1) - cy;
    const T bx = dx * fy - dy * fx, by = dx * fx + dy * fy;
    const T ux = hdot(2 * k) - vx, uy = hdot(2 * k + 1) - vy;
    qdot(ClusterLayout::bx(k)) = ux * fy - uy * fx - thetadot * by;
    qdot(ClusterLayout::by(k)) = ux * fx + uy * fy + thetadot * bx;
  }
  qdot(L.xc()) = vx;
  qdot(L.yc()) = vy;
  qdot(L.theta()) = thetadot;
}

/// hdot = J^-1 qdot at q (docs/model.md §2.7):
///   rdot_i = cdot + thetadot (by_i e_r - bx_i e_f) + bxdot_i e_r + bydot_i e_f,
/// with bdot_1 = (0, rho1dot) and bdot_N = -sum_{i<N} bdot_i.
template <typename T>
void cluster_point_velocity(const Eigen::Ref<const VecXT<T>>& q,
                            const Eigen::Ref<const VecXT<T>>& qdot, Eigen::Ref<VecXT<T>> hdot) {
  using std::cos;
  using std::sin;
  const int n = static_cast<int>(q.size()) / 2;
  const ClusterLayout L{n};
  const T s = sin(q(L.theta())), c = cos(q(L.theta()));
  const T thetadot = qdot(L.theta());
  for (int k = 0; k < n; ++k) {
    const auto [bx, by] = cluster_body<T>(q, k);
    const auto [bxd, byd] = cluster_body<T>(qdot, k);
    // In the body frame (e_r, e_f): (thetadot by + bxd, -thetadot bx + byd).
    const T vr = thetadot * by + bxd, vf = -thetadot * bx + byd;
    hdot(2 * k) = qdot(L.xc()) + vr * c + vf * s;
    hdot(2 * k + 1) = qdot(L.yc()) - vr * s + vf * c;
  }
}

/// True when theta is undefined: robot 1 within kMinLeaderRadius of the centroid.
inline bool cluster_degenerate(const Eigen::Ref<const VecX>& h) {
  const int n = static_cast<int>(h.size()) / 2;
  double cx = 0.0, cy = 0.0;
  for (int i = 0; i < n; ++i) {
    cx += h(2 * i);
    cy += h(2 * i + 1);
  }
  return std::hypot(h(0) - cx / n, h(1) - cy / n) < kMinLeaderRadius;
}

/// A formation's shape: its points P_i in the formation frame (x to the
/// right, y forward), robot 1's first. What the reference needs of it
/// (docs/model.md §3.6): the centred points Pb_i = P_i - mean(P) and the
/// constant part of q_d.
struct FormationShape {
  std::vector<std::array<double, 2>> points;

  int robots() const { return static_cast<int>(points.size()); }

  /// Empty if the shape can be held; else why not, as "shape: …" (fewer than
  /// 2 points, a non-finite or repeated point, robot 1 at the centroid).
  std::string problem() const {
    if (points.size() < 2)
      return "expected at least 2 points, got " + std::to_string(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      if (!std::isfinite(points[i][0]) || !std::isfinite(points[i][1]))
        return "point " + std::to_string(i + 1) + ": expected finite coordinates";
    // Repeated points: sorted, equal neighbours (O(N log N)).
    std::vector<std::pair<std::array<double, 2>, std::size_t>> sorted;
    sorted.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) sorted.emplace_back(points[i], i);
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t i = 1; i < sorted.size(); ++i)
      if (sorted[i].first == sorted[i - 1].first) {
        const auto [a, b] = std::minmax(sorted[i].second, sorted[i - 1].second);
        return "points " + std::to_string(a + 1) + " and " + std::to_string(b + 1) + " coincide";
      }
    const auto [px, py] = centred(0);
    if (std::hypot(px, py) < kMinLeaderRadius)
      return "robot 1's point is at the shape's centroid (theta would be undefined)";
    return {};
  }

  /// mean(P), the shape's centroid.
  std::array<double, 2> centroid() const {
    double mx = 0.0, my = 0.0;
    for (const auto& p : points) {
      mx += p[0];
      my += p[1];
    }
    const double n = static_cast<double>(points.size());
    return {mx / n, my / n};
  }

  /// Pb_i = P_i - mean(P).
  std::array<double, 2> centred(int i) const {
    const auto [mx, my] = centroid();
    const auto& p = points[static_cast<std::size_t>(i)];
    return {p[0] - mx, p[1] - my};
  }
};

/// What tune, gradient and sweep say to a scenario with reference.shape:
/// they take the triangle's six formation variables so far.
inline constexpr const char* kShapeNotTunable =
    "reference.shape: an N-robot formation can be simulated, not yet tuned, differentiated or "
    "swept (tune, gradient and sweep take the triangle's d1, d2, beta)";

/// A change of the formation's shape (docs/model.md §3.8): in [time_s,
/// time_s + duration_s] the points move from the shape before to `shape`
/// along P(t) = (1 - s) P + s Q, s = 35 u^4 - 84 u^5 + 70 u^6 - 20 u^7,
/// u = (t - time_s) / duration_s (C3: the first three derivatives of s
/// vanish at both ends).
struct ShapeChange {
  double time_s = 0.0;
  double duration_s = 0.0;
  FormationShape shape;
};

/// The shape of a virtual-structure reference over time: the first shape,
/// then its changes in time order (the last shape holds after the last).
struct FormationShapes {
  FormationShape initial;
  std::vector<ShapeChange> changes;

  int robots() const { return initial.robots(); }

  /// Empty if every shape can be held and the changes are well formed; else
  /// "reference.shape…: what is wrong" naming the key. Robot 1 must stay off
  /// the centroid during a change too: the centred points blend linearly,
  /// so |Pb_1(t)| is the distance from 0 to a segment, checked exactly.
  std::string problem() const {
    if (std::string p = initial.problem(); !p.empty()) return "reference.shape: " + p;
    if (robots() > kMaxRobots)
      return "reference.shape: at most " + std::to_string(kMaxRobots) + " points, got " +
             std::to_string(robots());
    const FormationShape* before = &initial;
    double free_from_s = -HUGE_VAL;
    for (std::size_t k = 0; k < changes.size(); ++k) {
      const ShapeChange& c = changes[k];
      const std::string key = "reference.shape_changes[" + std::to_string(k) + "]";
      if (!std::isfinite(c.time_s) || c.time_s < 0.0)
        return key + ".time: expected a finite number >= 0";
      if (!(c.duration_s > 0.0) || !std::isfinite(c.duration_s))
        return key + ".duration: expected a finite number > 0";
      if (c.time_s < free_from_s)
        return key + ".time: expected a change that starts after the previous one ends (at " +
               number_text(free_from_s) + " s)";
      if (c.shape.robots() != robots())
        return key + ".shape: expected " + std::to_string(robots()) +
               " points (one per robot), got " + std::to_string(c.shape.robots());
      if (std::string p = c.shape.problem(); !p.empty()) return key + ".shape: " + p;
      const auto [ax, ay] = before->centred(0);
      const auto [bx, by] = c.shape.centred(0);
      const double dx = bx - ax, dy = by - ay, dd = dx * dx + dy * dy;
      const double s = dd > 0.0 ? std::clamp(-(ax * dx + ay * dy) / dd, 0.0, 1.0) : 0.0;
      if (std::hypot(ax + s * dx, ay + s * dy) < kMinLeaderRadius)
        return key +
               ".shape: robot 1's point passes through the shape's centroid during the change "
               "(theta would be undefined)";
      free_from_s = c.time_s + c.duration_s;
      before = &c.shape;
    }
    return {};
  }
};

/// The centred points Pb_i(t) and their first two time derivatives
/// (docs/model.md §3.8), robot i's at [2i], [2i + 1] of each.
struct ShapeAtTime {
  explicit ShapeAtTime(int robots)
      : p(FormationVec::Zero(2 * robots)),
        dp(FormationVec::Zero(2 * robots)),
        ddp(FormationVec::Zero(2 * robots)) {}
  FormationVec p, dp, ddp;
};

/// s(u) of a shape change and its first two derivatives in u.
inline std::array<double, 3> shape_blend(double u) {
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u;
  return {u4 * (35.0 - 84.0 * u + 70.0 * u2 - 20.0 * u3),
          u3 * (140.0 - 420.0 * u + 420.0 * u2 - 140.0 * u3),
          u2 * (420.0 - 1680.0 * u + 2100.0 * u2 - 840.0 * u3)};
}

/// Pb(t), Pb'(t), Pb''(t) into `out` (sized for the shapes' robots;
/// allocates nothing).
inline void shape_at(const FormationShapes& shapes, double t_s, ShapeAtTime& out) {
  const FormationShape* from = &shapes.initial;
  const ShapeChange* moving = nullptr;
  for (const ShapeChange& c : shapes.changes) {
    if (t_s < c.time_s) break;
    if (t_s < c.time_s + c.duration_s) {
      moving = &c;
      break;
    }
    from = &c.shape;
  }
  const int n = from->robots();
  const auto [fx, fy] = from->centroid();
  for (int i = 0; i < n; ++i) {
    const auto& p = from->points[static_cast<std::size_t>(i)];
    out.p(2 * i) = p[0] - fx;
    out.p(2 * i + 1) = p[1] - fy;
  }
  out.dp.setZero();
  out.ddp.setZero();
  if (!moving) return;
  const double T = moving->duration_s;
  const auto [s, ds, dds] = shape_blend((t_s - moving->time_s) / T);
  const auto [qx, qy] = moving->shape.centroid();
  for (int i = 0; i < 2 * n; ++i) {
    const auto& q = moving->shape.points[static_cast<std::size_t>(i / 2)];
    const double d = (i % 2 == 0 ? q[0] - qx : q[1] - qy) - out.p(i);  // Qb - Pb
    out.p(i) += s * d;
    out.dp(i) = ds / T * d;
    out.ddp(i) = dds / (T * T) * d;
  }
}

/// The shape part of q_d (docs/model.md §3.6, §3.8) and its first two time
/// derivatives from Pb(t): rho1_d = |Pb_1|, the body coordinates b_i,d =
/// R(delta) Pb_i of robots 2 … N-1, delta = atan2(Pb_1.x, Pb_1.y) (theta_d
/// = theta_h + delta). Fills every entry of q_d, qdot_d, qddot_d except xc,
/// yc, theta; returns delta, delta', delta''.
template <typename V>
std::array<double, 3> shape_q(const ShapeAtTime& shape, V& q_d, V& qdot_d, V& qddot_d) {
  const int n = static_cast<int>(q_d.size()) / 2;
  const double x = shape.p(0), y = shape.p(1), xd = shape.dp(0), yd = shape.dp(1);
  const double xdd = shape.ddp(0), ydd = shape.ddp(1);
  const double rho2 = x * x + y * y, rho = std::sqrt(rho2);
  const double rhod = (x * xd + y * yd) / rho;
  const double delta = std::atan2(x, y);
  const double deltad = (y * xd - x * yd) / rho2;
  const double deltadd = (y * xdd - x * ydd) / rho2 - 2.0 * deltad * rhod / rho;
  q_d(ClusterLayout::rho1()) = rho;
  qdot_d(ClusterLayout::rho1()) = rhod;
  qddot_d(ClusterLayout::rho1()) = (xd * xd + yd * yd + x * xdd + y * ydd - rhod * rhod) / rho;
  // b = R(delta) p, R = [c -s; s c]; with J p = (-p.y, p.x):
  //   b' = R (delta' J p + p'),  b'' = R ((delta'' J - delta'^2) p + 2 delta' J p' + p'').
  const double c = std::cos(delta), s = std::sin(delta);
  for (int k = 1; k < n - 1; ++k) {
    const double px = shape.p(2 * k), py = shape.p(2 * k + 1);
    const double vx = shape.dp(2 * k), vy = shape.dp(2 * k + 1);
    const double ax = shape.ddp(2 * k), ay = shape.ddp(2 * k + 1);
    const double d1x = -deltad * py + vx, d1y = deltad * px + vy;
    const double d2x = -deltadd * py - deltad * deltad * px - 2.0 * deltad * vy + ax;
    const double d2y = deltadd * px - deltad * deltad * py + 2.0 * deltad * vx + ay;
    q_d(ClusterLayout::bx(k)) = c * px - s * py;
    q_d(ClusterLayout::by(k)) = s * px + c * py;
    qdot_d(ClusterLayout::bx(k)) = c * d1x - s * d1y;
    qdot_d(ClusterLayout::by(k)) = s * d1x + c * d1y;
    qddot_d(ClusterLayout::bx(k)) = c * d2x - s * d2y;
    qddot_d(ClusterLayout::by(k)) = s * d2x + c * d2y;
  }
  return {delta, deltad, deltadd};
}

}  // namespace formtune
