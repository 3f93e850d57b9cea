// Formation model (docs/model.md §2): inverse kinematics, the analytic Jacobian
// against central finite differences, J_R and its closed-form inverse.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "formtune/models/formation.hpp"

namespace formtune {
namespace {

Vec6 random_q(std::mt19937& rng) {
  std::uniform_real_distribution<double> d(0.5, 3.0), beta(0.2, 2.9), pos(-20, 20), th(-3.1, 3.1);
  Vec6 q;
  q << d(rng), d(rng), beta(rng), pos(rng), pos(rng), th(rng);
  return q;
}

TEST(FormationTest, ForwardOfInverseIsIdentity) {
  std::mt19937 rng(7);
  for (int n = 0; n < 200; ++n) {
    const Vec6 q = random_q(rng);
    const Vec6 back = formation_q<double>(formation_inverse<double>(q));
    for (int k = 0; k < 5; ++k) EXPECT_NEAR(back(k), q(k), 1e-12 * (1 + std::abs(q(k)))) << k;
    EXPECT_NEAR(wrap_angle(back(kTheta) - q(kTheta)), 0.0, 1e-12);
  }
}

TEST(FormationTest, InverseKinematicsPlacesRobotsCounterClockwiseWithR1OnTop) {
  Vec6 q;
  q << 2.0, 2.0, M_PI / 3, 0.0, 0.0, 0.0;
  const Vec6 h = formation_inverse<double>(q);
  EXPECT_GT(h(1), h(3));  // r1 above r2
  EXPECT_GT(h(1), h(5));  // and above r3
  EXPECT_LT(h(2), h(4));  // r2 lower-left, r3 lower-right
  EXPECT_NEAR(h(0), 0.0, 1e-12);
}

TEST(FormationTest, PaperPresetStartMatchesClosedForm) {
  // r1 = (10.5, 1.5), r2 = (9.5, 0), r3 = (11.5, -0.5): d1 = |r1 - r2| = sqrt(1 + 2.25).
  Vec6 h;
  h << 10.5, 1.5, 9.5, 0.0, 11.5, -0.5;
  const Vec6 q = formation_q<double>(h);
  EXPECT_NEAR(q(kD1), std::sqrt(3.25), 1e-15);
  EXPECT_NEAR(q(kD2), std::sqrt(5.0), 1e-15);
  EXPECT_NEAR(q(kXc), 10.5, 1e-15);
  EXPECT_NEAR(q(kYc), 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(q(kTheta), 0.0, 1e-15);  // r1 straight above the centroid
  const double cos_beta = ((-1.0) * 1.0 + (-1.5) * (-2.0)) / (q(kD1) * q(kD2));
  EXPECT_NEAR(q(kBeta), std::acos(cos_beta), 1e-14);
}

TEST(FormationTest, JacobianMatchesCentralFiniteDifferences) {
  std::mt19937 rng(11);
  const double eps = 1e-6;
  for (int n = 0; n < 100; ++n) {
    const Vec6 h = formation_inverse<double>(random_q(rng));
    const Mat6 J = formation_jacobian<double>(h);
    for (int c = 0; c < 6; ++c) {
      Vec6 hp = h, hm = h;
      hp(c) += eps;
      hm(c) -= eps;
      Vec6 dq = formation_q<double>(hp) - formation_q<double>(hm);
      dq(kTheta) = wrap_angle(dq(kTheta));
      // Central differences: truncation O(eps² q''') ~ 1e-12, rounding ~1e-16/eps ~ 1e-10.
      for (int r = 0; r < 6; ++r)
        EXPECT_NEAR(J(r, c), dq(r) / (2 * eps), 1e-7 * (1 + std::abs(J(r, c)))) << r << "," << c;
    }
  }
}

TEST(FormationTest, JacobianOfMirroredTriangleUsesTheCrossSign) {
  // Clockwise placement (mirror image): cross product negative, same q.
  Vec6 h;
  h << 0.0, 1.0, 1.0, -0.5, -1.0, -0.4;
  const Mat6 J = formation_jacobian<double>(h);
  const double eps = 1e-6;
  for (int c = 0; c < 6; ++c) {
    Vec6 hp = h, hm = h;
    hp(c) += eps;
    hm(c) -= eps;
    EXPECT_NEAR(J(kBeta, c),
                (formation_q<double>(hp)(kBeta) - formation_q<double>(hm)(kBeta)) / (2 * eps),
                1e-7);
  }
}

TEST(FormationTest, RobotJacobianInverseIsExact) {
  Eigen::Vector3d psi(0.3, -2.0, 4.0);
  Vec6 U;
  U << 0.4, -0.2, 1.0, 0.5, -0.3, 0.1;
  const Vec6 hdot = robot_point_velocities<double>(psi, U, 0.2);
  EXPECT_NEAR((robot_velocities_from_points<double>(psi, hdot, 0.2) - U).norm(), 0.0, 1e-14);
  // Block 1 by hand: xdot = u cos psi - a w sin psi.
  EXPECT_NEAR(hdot(0), 0.4 * std::cos(0.3) + 0.2 * 0.2 * std::sin(0.3), 1e-15);
}

TEST(FormationTest, WrapAngleIsHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(M_PI), M_PI);
  EXPECT_DOUBLE_EQ(wrap_angle(-M_PI), M_PI);
  EXPECT_NEAR(wrap_angle(3 * M_PI + 0.1), -M_PI + 0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.25), -0.25, 0.0);
}

TEST(FormationTest, DegenerateFormationsAreDetected) {
  Vec6 collinear, coincident, centroid, fine;
  collinear << 0, 0, 1, 0, 2, 0;
  coincident << 0, 0, 0, 0, 1, 1;
  centroid << 0, 0, 1, 0, -1, 0;  // r1 at the centroid (and collinear); collinear wins first
  fine << 0, 1, -1, 0, 1, 0;
  EXPECT_EQ(check_formation(collinear), FormationDegeneracy::kCollinear);
  EXPECT_EQ(check_formation(coincident), FormationDegeneracy::kCoincident);
  EXPECT_NE(check_formation(centroid), FormationDegeneracy::kNone);
  EXPECT_EQ(check_formation(fine), FormationDegeneracy::kNone);
}

}  // namespace
}  // namespace formtune
