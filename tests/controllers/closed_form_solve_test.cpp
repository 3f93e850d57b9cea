// The control step solves J J_R U_c = v in closed form (cascade.cpp). Check it,
// and its AD derivative Udot_c, against the straightforward version — J and v
// from outer_rhs on Jets, one PartialPivLU of J, d(J^-1 v) = J^-1 (dv - dJ J^-1 v)
// — on random formations of both orientations, for all six cascades.
#include <gtest/gtest.h>

#include <ceres/jet.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <random>

#include "formtune/controllers/cascade.hpp"
#include "formtune/simulation/continuous_control.hpp"

namespace formtune {
namespace {

struct Reference {
  Vec6 U_c, Udot_c;
};

/// The LU version of the outer law (what the controller computed before the
/// closed form), with the same seeding of the Jets.
Reference lu_outer(const CascadeController& c, const FormationState& x, const Vec6& z_F,
                   const ReferenceSample& ref) {
  using Jet = ceres::Jet<double, 1>;
  const double a = c.config().a_m;
  const Vec6 hdot = robot_point_velocities<double>(x.psi, x.U, a);
  Vec6 q_error = ref.q_d - formation_q<double>(x.h);
  q_error(kTheta) = wrap_angle(q_error(kTheta));
  Vec6T<Jet> h, zF, qd, qdotd;
  Vec3T<Jet> psi;
  for (int k = 0; k < 6; ++k) {
    h(k) = Jet(x.h(k), 0);
    h(k).v(0) = hdot(k);
    zF(k) = Jet(z_F(k), 0);
    zF(k).v(0) = q_error(k);
    qd(k) = Jet(ref.q_d(k), 0);
    qd(k).v(0) = ref.qdot_d(k);
    qdotd(k) = Jet(ref.qdot_d(k), 0);
    qdotd(k).v(0) = ref.qddot_d(k);
  }
  for (int i = 0; i < 3; ++i) {
    psi(i) = Jet(x.psi(i), 0);
    psi(i).v(0) = x.U(2 * i + 1);
  }
  Mat6T<Jet> J_j;
  Vec6T<Jet> v_j, e_j;
  c.outer_rhs<Jet>(h, zF, qd, qdotd, J_j, v_j, e_j);
  Mat6 J, Jdot;
  Vec6 v, vdot;
  for (int r = 0; r < 6; ++r) {
    v(r) = v_j(r).a;
    vdot(r) = v_j(r).v(0);
    for (int k = 0; k < 6; ++k) {
      J(r, k) = J_j(r, k).a;
      Jdot(r, k) = J_j(r, k).v(0);
    }
  }
  const Eigen::PartialPivLU<Mat6> lu(J);
  const Vec6 y = lu.solve(v);
  const Vec6 ydot = lu.solve(vdot - Jdot * y);
  Vec6T<Jet> y_j;
  for (int k = 0; k < 6; ++k) {
    y_j(k) = Jet(y(k), 0);
    y_j(k).v(0) = ydot(k);
  }
  const Vec6T<Jet> U = robot_velocities_from_points<Jet>(psi, y_j, a);
  Reference r;
  for (int k = 0; k < 6; ++k) {
    r.U_c(k) = U(k).a;
    r.Udot_c(k) = U(k).v(0);
  }
  return r;
}

TEST(ClosedFormSolveTest, MatchesTheLuSolveAndItsDerivative) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> pos(-3.0, 3.0), ang(-4.0, 4.0), vel(-0.5, 0.5);
  ReferenceSpec spec;
  spec.rate_rad_per_s = 0.2;
  int checked = 0, clockwise = 0;
  for (auto name : kCascadeNames) {
    CascadeConfig config;
    config.kind = *parse_cascade_name(name);
    const CascadeController controller(config);
    for (int trial = 0; trial < 200; ++trial) {
      FormationState x;
      for (int k = 0; k < 6; ++k) x.h(k) = pos(rng);
      for (int i = 0; i < 3; ++i) x.psi(i) = ang(rng);
      for (int k = 0; k < 6; ++k) x.U(k) = vel(rng);
      if (check_formation(x.h) != FormationDegeneracy::kNone) continue;
      // Keep away from the near-singular configurations, where both solves
      // lose digits and the comparison would only measure conditioning.
      const Mat6 J = formation_jacobian<double>(x.h);
      const Eigen::JacobiSVD<Mat6> svd(J);
      const double cond = svd.singularValues()(0) / svd.singularValues()(5);
      if (cond > 1e3) continue;
      Vec6 z_F;
      for (int k = 0; k < 6; ++k) z_F(k) = vel(rng);
      const ReferenceSample ref = evaluate_reference(spec, 10.0 * (trial % 7));
      ControlOutput out;
      step_continuous(controller, x, z_F, Vec6::Zero(), ref, out);
      ASSERT_EQ(out.degeneracy, FormationDegeneracy::kNone);
      const Reference lu = lu_outer(controller, x, z_F, ref);
      const double scale_U = 1.0 + lu.U_c.norm(), scale_Ud = 1.0 + lu.Udot_c.norm();
      EXPECT_LT((out.U_c - lu.U_c).norm(), 1e-12 * cond * scale_U) << name << " " << trial;
      EXPECT_LT((out.Udot_c - lu.Udot_c).norm(), 1e-11 * cond * scale_Ud) << name << " " << trial;
      ControlOutput plain;
      controller.outer_double(x, z_F, ref, plain);
      EXPECT_LT((plain.U_c - lu.U_c).norm(), 1e-12 * cond * scale_U) << name << " " << trial;
      const double ax = x.h(2) - x.h(0), ay = x.h(3) - x.h(1);
      const double bx = x.h(4) - x.h(0), by = x.h(5) - x.h(1);
      if (ax * by - ay * bx < 0) ++clockwise;
      ++checked;
    }
  }
  EXPECT_GT(checked, 300);
  EXPECT_GT(clockwise, 100);  // both orientations (the sign of beta's row) are covered
}

TEST(ClosedFormSolveTest, DegenerateFormationsAreReportedNotNaN) {
  CascadeConfig config;
  config.kind = *parse_cascade_name("pd-smcv");
  const CascadeController controller(config);
  const ReferenceSample ref = evaluate_reference(ReferenceSpec{}, 0.0);
  // r1 at the centroid is the midpoint of r2 r3, so it is reported as collinear.
  const Vec6 cases[] = {
      (Vec6() << 0, 0, 1, 1, 2, 2).finished(),        // collinear
      (Vec6() << 0, 0, 0, 0, 2, 1).finished(),        // r1 = r2
      (Vec6() << 0, 0, 1, 0, 1, 0).finished(),        // r2 = r3
      (Vec6() << 0, 0, -1, -1, 1, 1).finished(),      // r1 at the centroid
      (Vec6() << 0, 0, 1, 2e-7, 2, 4e-7).finished(),  // nearly collinear
  };
  for (const Vec6& h : cases) {
    FormationState x;
    x.h = h;
    ControlOutput out, plain;
    step_continuous(controller, x, Vec6::Zero(), Vec6::Zero(), ref, out);
    controller.outer_double(x, Vec6::Zero(), ref, plain);
    EXPECT_EQ(out.degeneracy, check_formation(h));
    EXPECT_EQ(plain.degeneracy, check_formation(h));
    EXPECT_NE(out.degeneracy, FormationDegeneracy::kNone);
  }
}

}  // namespace
}  // namespace formtune
