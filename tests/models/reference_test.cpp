// References (docs/model.md §3): analytic derivatives against central finite differences.
#include <gtest/gtest.h>

#include <memory>
#include <numbers>
#include <vector>

#include "formtune/models/reference.hpp"

namespace formtune {
namespace {

void expect_derivatives_match(const ReferenceSpec& ref) {
  const double eps = 1e-4;
  for (double t = 0.0; t < 700.0; t += 13.7) {
    const ReferenceSample r = evaluate_reference(ref, t);
    const ReferenceSample p = evaluate_reference(ref, t + eps),
                          m = evaluate_reference(ref, t - eps);
    for (int k = 0; k < 6; ++k) {
      double dq = p.q_d(k) - m.q_d(k);
      if (k == kTheta) dq = wrap_angle(dq);
      // O(eps²) truncation of central differences on functions of frequency <= 2 rate.
      EXPECT_NEAR(r.qdot_d(k), dq / (2 * eps), 1e-7) << "qdot " << k << " t=" << t;
      EXPECT_NEAR(r.qddot_d(k), (p.qdot_d(k) - m.qdot_d(k)) / (2 * eps), 1e-7) << "qddot " << k;
    }
  }
}

TEST(ReferenceTest, CircleDerivativesMatchFiniteDifferences) {
  ReferenceSpec ref;
  ref.rate_rad_per_s = 0.05;
  expect_derivatives_match(ref);
}

TEST(ReferenceTest, LemniscateDerivativesMatchFiniteDifferences) {
  ReferenceSpec ref;
  ref.type = PathType::kLemniscate;
  ref.rate_rad_per_s = -0.07;
  ref.radius_m = 6.0;
  expect_derivatives_match(ref);
}

TEST(ReferenceTest, ALineIsTheStartPlusSpeedTimesTheUnitDirection) {
  ReferenceSpec ref;
  ref.type = PathType::kLine;
  ref.line_x0_m = -2.0;
  ref.line_y0_m = 3.0;
  ref.line_ux = 0.6;  // the reader's d / |d| for d = (3, -4)
  ref.line_uy = -0.8;
  ref.line_speed_m_per_s = 0.25;
  expect_derivatives_match(ref);
  for (const double t : {0.0, 4.0, 123.5}) {
    const ReferenceSample r = evaluate_reference(ref, t);
    // Exact: a product and a sum of doubles, within one rounding each.
    EXPECT_NEAR(r.q_d(kXc), -2.0 + 0.25 * t * 0.6, 1e-14 * (1.0 + t));
    EXPECT_NEAR(r.q_d(kYc), 3.0 - 0.25 * t * 0.8, 1e-14 * (1.0 + t));
    EXPECT_DOUBLE_EQ(r.qdot_d(kXc), 0.15);
    EXPECT_DOUBLE_EQ(r.qdot_d(kYc), -0.2);
    EXPECT_EQ(r.qddot_d(kXc), 0.0);
    // The tangent heading is the direction's, constant: atan2(dx, dy).
    EXPECT_DOUBLE_EQ(r.q_d(kTheta), std::atan2(0.6, -0.8));
    EXPECT_EQ(r.qdot_d(kTheta), 0.0);
    EXPECT_EQ(r.qddot_d(kTheta), 0.0);
  }
}

TEST(ReferenceTest, PaperCircleHasThetaMinusRateT) {
  ReferenceSpec ref;  // defaults: the paper's circle
  for (double t : {0.0, 10.0, 50.0, 400.0}) {
    const ReferenceSample r = evaluate_reference(ref, t);
    EXPECT_NEAR(r.q_d(kXc), 1 + 10 * std::cos(0.01 * t), 1e-13);
    EXPECT_NEAR(r.q_d(kYc), 1 + 10 * std::sin(0.01 * t), 1e-13);
    EXPECT_NEAR(wrap_angle(r.q_d(kTheta) + 0.01 * t), 0.0, 1e-13);
    EXPECT_NEAR(r.qdot_d(kTheta), -0.01, 1e-15);
    EXPECT_NEAR(r.qddot_d(kTheta), 0.0, 1e-15);
  }
}

TEST(ReferenceTest, ConstantThetaHasZeroDerivatives) {
  ReferenceSpec ref;
  ref.theta_tangent = false;
  ref.theta_const_rad = 0.7;
  const ReferenceSample r = evaluate_reference(ref, 12.0);
  EXPECT_DOUBLE_EQ(r.q_d(kTheta), 0.7);
  EXPECT_DOUBLE_EQ(r.qdot_d(kTheta), 0.0);
  EXPECT_DOUBLE_EQ(r.qddot_d(kD1), 0.0);
}

TEST(ReferenceTest, AWaypointPathThatStopsHoldsItsLastTangentHeading) {
  // x = -t^3, y = 0 (a cubic: the quintic spline reproduces it exactly).
  // The path moves along -x (theta = atan2(x', y') = -pi/2) except at t = 0,
  // where |x'| = 3 t^2 < 1e-9 m/s for |t| < 1.8e-5 s: there the heading is
  // held at the tangent of the latest moving waypoint (t = -1: -pi/2) with
  // zero derivatives, instead of atan2(0, 0).
  std::vector<double> t, x, y;
  for (int i = -5; i <= 5; ++i) {
    t.push_back(i);
    x.push_back(-static_cast<double>(i * i * i));  // moving along -x: theta = -pi/2
    y.push_back(0.0);
  }
  ReferenceSpec ref;
  ref.type = PathType::kWaypoints;
  ref.waypoints = std::make_shared<const WaypointPath>(t, x, y);
  ASSERT_TRUE(ref.waypoints->moves());
  for (const double at : {0.0, 1e-6, -1e-6}) {
    const ReferenceSample r = evaluate_reference(ref, at);
    EXPECT_EQ(heading_source(ref, centroid_path(ref, at)), HeadingSource::kHeld) << at;
    EXPECT_NEAR(r.q_d(kTheta), -std::numbers::pi / 2, 1e-12) << at;
    EXPECT_EQ(r.qdot_d(kTheta), 0.0) << at;
    EXPECT_EQ(r.qddot_d(kTheta), 0.0) << at;
  }
  // Away from the stop, the tangent itself.
  const ReferenceSample r = evaluate_reference(ref, 0.5);
  EXPECT_EQ(heading_source(ref, centroid_path(ref, 0.5)), HeadingSource::kTangent);
  EXPECT_NEAR(r.q_d(kTheta), -std::numbers::pi / 2, 1e-12);
  // Where the first waypoint itself is still, the first moving one's heading
  // is held (x = t^3 from t = 0: still at t = 0, moving along +x after).
  std::vector<double> t2, x2, y2;
  for (int i = 0; i <= 6; ++i) {
    t2.push_back(i);
    x2.push_back(static_cast<double>(i * i * i));
    y2.push_back(0.0);
  }
  ref.waypoints = std::make_shared<const WaypointPath>(t2, x2, y2);
  EXPECT_NEAR(evaluate_reference(ref, 0.0).q_d(kTheta), std::numbers::pi / 2, 1e-12);
  // A path that never moves has no tangent at all.
  EXPECT_FALSE(WaypointPath(t2, std::vector<double>(7, 1.0), y2).moves());
}

}  // namespace
}  // namespace formtune
