// The virtual-structure cluster space of N robots (models/virtual_structure.hpp,
// docs/model.md §2.7): the inverse inverts the forward map, the Jacobian
// applied matches finite differences of the forward map, its inverse applied
// inverts it, and the shape's q_d is the forward map of the desired points.
#include "formtune/models/virtual_structure.hpp"

#include "formtune/models/reference.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

namespace formtune {
namespace {

// Robots scattered around (3, -2) within 5 m, robot 1 well away from the centroid.
VecX scattered_points(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  VecX h(2 * n);
  for (int i = 0; i < n; ++i) {
    h(2 * i) = 3.0 + u(rng);
    h(2 * i + 1) = -2.0 + u(rng);
  }
  h(0) += 8.0;  // rho1 >= ~3 m: theta well defined
  return h;
}

VecX forward(const VecX& h) {
  VecX q(h.size());
  cluster_q<double>(h, q);
  return q;
}

class ClusterSpace : public ::testing::TestWithParam<int> {};

TEST_P(ClusterSpace, TheInverseInvertsTheForwardMap) {
  const int n = GetParam();
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const VecX h = scattered_points(n, seed);
    const VecX q = forward(h);
    VecX back(h.size());
    cluster_inverse<double>(q, back);
    // Positions of ~10 m through a rotation and sums of N terms: 1e-12 m is
    // a few hundred ulps, far below any error of the map.
    EXPECT_LT((back - h).cwiseAbs().maxCoeff(), 1e-12) << "N = " << n << ", seed " << seed;
    // And the other way: q -> h -> q.
    EXPECT_LT((forward(back) - q).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST_P(ClusterSpace, TheJacobianIsTheForwardMapsDerivative) {
  const int n = GetParam();
  const VecX h = scattered_points(n, 11);
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  VecX hdot(2 * n);
  for (int i = 0; i < 2 * n; ++i) hdot(i) = g(rng);
  VecX qdot(2 * n);
  cluster_velocity<double>(h, hdot, qdot);
  // Central differences along hdot: truncation ~ eps_h^2 |q'''| ~ 1e-10 for
  // unit curvature scales of a few metres, rounding ~ 1e-16 * 10 / eps_h ~ 1e-11.
  const double eps = 1e-5;
  const VecX fd = (forward(h + eps * hdot) - forward(h - eps * hdot)) / (2.0 * eps);
  EXPECT_LT((fd - qdot).cwiseAbs().maxCoeff(), 1e-8) << "N = " << n;
}

TEST_P(ClusterSpace, TheInverseJacobianInvertsTheJacobian) {
  const int n = GetParam();
  const VecX h = scattered_points(n, 23);
  const VecX q = forward(h);
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  VecX qdot(2 * n);
  for (int i = 0; i < 2 * n; ++i) qdot(i) = g(rng);
  VecX hdot(2 * n), again(2 * n);
  cluster_point_velocity<double>(q, qdot, hdot);
  cluster_velocity<double>(h, hdot, again);
  EXPECT_LT((again - qdot).cwiseAbs().maxCoeff(), 1e-12) << "N = " << n;
  // And the derivative of the inverse map along qdot.
  const double eps = 1e-5;
  VecX hp(2 * n), hm(2 * n);
  cluster_inverse<double>(q + eps * qdot, hp);
  cluster_inverse<double>(q - eps * qdot, hm);
  EXPECT_LT(((hp - hm) / (2.0 * eps) - hdot).cwiseAbs().maxCoeff(), 1e-8);
}

INSTANTIATE_TEST_SUITE_P(Robots, ClusterSpace, ::testing::Values(2, 3, 4, 5, 8, 20, 100),
                         [](const auto& info) { return std::to_string(info.param) + "robots"; });

TEST(ClusterSpace, VariablesAreNamedInOrder) {
  EXPECT_THAT(cluster_variable_names(2), ::testing::ElementsAre("rho1", "xc", "yc", "theta"));
  EXPECT_THAT(cluster_variable_names(4),
              ::testing::ElementsAre("rho1", "bx2", "by2", "bx3", "by3", "xc", "yc", "theta"));
  const ClusterLayout L{4};
  EXPECT_EQ(L.size(), 8);
  EXPECT_EQ(ClusterLayout::bx(2), 3);
  EXPECT_EQ(ClusterLayout::by(2), 4);
  EXPECT_EQ(L.xc(), 5);
  EXPECT_EQ(L.theta(), 7);
}

TEST(ClusterSpace, ThetaAndBodyCoordinatesFollowThePapersConvention) {
  // Robot 1 straight ahead (+y) of the centroid: theta = 0, e_r = +x.
  // Three robots: (0, 2), (1, -1), (-1, -1); centroid (0, 0).
  VecX h(6);
  h << 0.0, 2.0, 1.0, -1.0, -1.0, -1.0;
  const VecX q = forward(h);
  EXPECT_NEAR(q(0), 2.0, 1e-15);   // rho1
  EXPECT_NEAR(q(1), 1.0, 1e-15);   // bx2: to the right
  EXPECT_NEAR(q(2), -1.0, 1e-15);  // by2: behind
  EXPECT_NEAR(q(3), 0.0, 1e-15);   // xc
  EXPECT_NEAR(q(4), 0.0, 1e-15);   // yc
  EXPECT_NEAR(q(5), 0.0, 1e-15);   // theta
  // Rotated by +pi/2 (robot 1 toward +x): theta = pi/2, same body coordinates.
  VecX r(6);
  for (int i = 0; i < 3; ++i) {
    r(2 * i) = h(2 * i + 1);
    r(2 * i + 1) = -h(2 * i);
  }
  const VecX qr = forward(r);
  EXPECT_NEAR(qr(5), std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(qr(1), 1.0, 1e-15);
  EXPECT_NEAR(qr(2), -1.0, 1e-15);
}

TEST(ClusterSpace, ALineOfRobotsIsNotDegenerateButALeaderAtTheCentroidIs) {
  VecX line(6);
  line << 0.0, 2.0, 0.0, 0.0, 0.0, -2.0;  // robot 1 ahead, 2 at the centroid, 3 behind
  EXPECT_FALSE(cluster_degenerate(line));
  const VecX q = forward(line);
  VecX back(6);
  cluster_inverse<double>(q, back);
  EXPECT_LT((back - line).cwiseAbs().maxCoeff(), 1e-15);
  VecX centred(6);
  centred << 0.0, 0.0, 1.0, 0.0, -1.0, 0.0;
  EXPECT_TRUE(cluster_degenerate(centred));
}

TEST(FormationShape, RefusesWhatCannotBeHeld) {
  EXPECT_THAT((FormationShape{{{0.0, 1.0}}}.problem()), ::testing::HasSubstr("at least 2 points"));
  EXPECT_THAT((FormationShape{{{0.0, 1.0}, {0.0, NAN}}}.problem()),
              ::testing::HasSubstr("point 2: expected finite"));
  EXPECT_THAT((FormationShape{{{0.0, 1.0}, {1.0, 0.0}, {0.0, 1.0}}}.problem()),
              ::testing::HasSubstr("points 1 and 3 coincide"));
  EXPECT_THAT((FormationShape{{{0.0, 0.0}, {1.0, 0.0}, {-1.0, 0.0}}}.problem()),
              ::testing::HasSubstr("robot 1's point is at the shape's centroid"));
  EXPECT_EQ((FormationShape{{{0.0, 1.0}, {0.0, -1.0}}}.problem()), "");
}

// The shape's q_d is the forward map of the desired points
// r_i,d = c_d + Pb_i.x e_r(theta_h) + Pb_i.y e_f(theta_h) (docs/model.md §3.5).
TEST(FormationShape, ShapeQIsTheForwardMapOfTheDesiredPoints) {
  const FormationShape wedge{{{0.0, 2.0}, {-1.5, 0.5}, {1.5, 0.5}, {-3.0, -1.0}, {3.0, -1.0}}};
  ASSERT_EQ(wedge.problem(), "");
  for (const double theta_h : {0.0, 0.7, -2.5, 3.0}) {
    const int n = wedge.robots();
    VecX q_d(2 * n), qdot_d(2 * n), qddot_d(2 * n);
    ShapeAtTime at(n);
    shape_at(FormationShapes{wedge, {}}, 0.0, at);
    const double delta = shape_q(at, q_d, qdot_d, qddot_d)[0];
    EXPECT_EQ(qdot_d.head(2 * n - 3).cwiseAbs().maxCoeff(), 0.0);  // a constant shape
    const ClusterLayout L{n};
    q_d(L.xc()) = 4.0;
    q_d(L.yc()) = -1.0;
    q_d(L.theta()) = wrap_angle(theta_h + delta);
    VecX h(2 * n);
    const double er[2] = {std::cos(theta_h), -std::sin(theta_h)};
    const double ef[2] = {std::sin(theta_h), std::cos(theta_h)};
    for (int i = 0; i < n; ++i) {
      const auto [px, py] = wedge.centred(i);
      h(2 * i) = 4.0 + px * er[0] + py * ef[0];
      h(2 * i + 1) = -1.0 + px * er[1] + py * ef[1];
    }
    const VecX q = forward(h);
    EXPECT_LT((q - q_d).cwiseAbs().maxCoeff(), 1e-13) << "theta_h = " << theta_h;
  }
}

// docs/model.md §3.8: s(u) is C3; s, s', s'' are 0, 0, 0 at u = 0 and 1, 0, 0 at u = 1.
TEST(ShapeChanges, TheBlendStartsAndEndsAtRest) {
  const auto [s0, ds0, dds0] = shape_blend(0.0);
  const auto [s1, ds1, dds1] = shape_blend(1.0);
  EXPECT_EQ(s0, 0.0);
  EXPECT_EQ(ds0, 0.0);
  EXPECT_EQ(dds0, 0.0);
  EXPECT_NEAR(s1, 1.0, 1e-15);
  EXPECT_NEAR(ds1, 0.0, 1e-12);
  EXPECT_NEAR(dds1, 0.0, 1e-12);
  // s' and s'' are the derivatives of s (central differences, h = 1e-5:
  // truncation ~ h^2 times the next derivative, about 1e-9).
  for (const double u : {0.1, 0.37, 0.5, 0.81}) {
    const double h = 1e-5;
    EXPECT_NEAR(shape_blend(u)[1], (shape_blend(u + h)[0] - shape_blend(u - h)[0]) / (2 * h), 1e-8);
    EXPECT_NEAR(shape_blend(u)[2], (shape_blend(u + h)[1] - shape_blend(u - h)[1]) / (2 * h), 1e-7);
  }
}

// q_d, qdot_d, qddot_d through a shape change (a line abreast of 8 turning
// into a column) on the paper's circle: the derivatives against central
// differences of the values (h = 1e-5 s; q_d is C3 in t, so the truncation
// is ~h^2 times the third derivative, far below the tolerance), and the
// shape before and after.
TEST(ShapeChanges, TheReferenceDerivativesAreExactThroughAChange) {
  auto shapes = std::make_shared<FormationShapes>();
  for (int i = 0; i < 8; ++i) shapes->initial.points.push_back({-5.25 + 1.5 * i, 0.0});
  ShapeChange change{20.0, 15.0, {}};
  for (int i = 0; i < 8; ++i) change.shape.points.push_back({0.0, 5.25 - 1.5 * i});
  shapes->changes.push_back(change);
  ASSERT_EQ(shapes->problem(), "");
  ReferenceSpec ref;  // the paper's circle (rate 0.01 rad/s), theta tangent
  ref.shape = shapes;
  const double h = 1e-5;
  double moving = 0.0;  // the largest shape-variable rate seen
  for (const double t : {21.0, 27.5, 30.2, 34.0}) {
    const ReferenceSampleN r = evaluate_reference_n(ref, t);
    const ReferenceSampleN plus = evaluate_reference_n(ref, t + h);
    const ReferenceSampleN minus = evaluate_reference_n(ref, t - h);
    const FormationVec dq = (plus.q_d - minus.q_d) / (2 * h);
    const FormationVec ddq = (plus.qdot_d - minus.qdot_d) / (2 * h);
    EXPECT_LT((dq - r.qdot_d).cwiseAbs().maxCoeff(), 1e-7) << "t = " << t;
    EXPECT_LT((ddq - r.qddot_d).cwiseAbs().maxCoeff(), 1e-7) << "t = " << t;
    moving = std::max(moving, r.qdot_d.head(13).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(moving, 0.1);  // the shape moves (at the midpoint, 27.5 s, rho1' = 0 by symmetry)
  // Before the change the line abreast, after it the column: rho1 = 5.25 m
  // both; delta = -pi/2 (robot 1 to the left) before, 0 (in front) after.
  const ClusterLayout L{8};
  const ReferenceSampleN before = evaluate_reference_n(ref, 10.0);
  const ReferenceSampleN after = evaluate_reference_n(ref, 40.0);
  const double tangent_before = std::atan2(-std::sin(0.1), std::cos(0.1));
  const double tangent_after = std::atan2(-std::sin(0.4), std::cos(0.4));
  EXPECT_NEAR(before.q_d(0), 5.25, 1e-12);
  EXPECT_NEAR(after.q_d(0), 5.25, 1e-12);
  EXPECT_NEAR(before.q_d(L.theta()), tangent_before - std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(after.q_d(L.theta()), tangent_after, 1e-12);
  EXPECT_EQ(after.qdot_d.head(13).cwiseAbs().maxCoeff(), 0.0);
}

TEST(ShapeChanges, BadChangesNameTheKey) {
  auto line = [](int n, double dy) {
    FormationShape s;
    for (int i = 0; i < n; ++i) s.points.push_back({1.5 * i, dy * i});
    return s;
  };
  FormationShapes shapes{line(3, 0.5), {}};
  shapes.changes = {{5.0, -1.0, line(3, 1.0)}};
  EXPECT_EQ(shapes.problem(), "reference.shape_changes[0].duration: expected a finite number > 0");
  shapes.changes = {{5.0, 2.0, line(3, 1.0)}, {6.0, 2.0, line(3, 0.5)}};
  EXPECT_EQ(shapes.problem(),
            "reference.shape_changes[1].time: expected a change that starts after the previous "
            "one ends (at 7 s)");
  shapes.changes = {{5.0, 2.0, line(4, 1.0)}};
  EXPECT_EQ(shapes.problem(),
            "reference.shape_changes[0].shape: expected 3 points (one per robot), got 4");
  // Robot 1's centred point goes from (-1.5, -0.5) to (1.5, 0.5): through the centroid.
  const FormationShape mirrored{{{3.0, 1.0}, {1.5, 0.5}, {0.0, 0.0}}};
  shapes.changes = {{5.0, 2.0, mirrored}};
  EXPECT_THAT(shapes.problem(), ::testing::HasSubstr("passes through the shape's centroid"));
  shapes.changes.clear();
  shapes.initial.points = {{0.5, 0.0}, {0.0, 0.0}, {1.0, 0.0}};
  EXPECT_THAT(shapes.problem(), ::testing::HasSubstr("robot 1's point is at the shape's centroid"));
}

}  // namespace
}  // namespace formtune
