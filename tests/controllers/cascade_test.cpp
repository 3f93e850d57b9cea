// Cascade controllers (docs/model.md §4): the AD derivative Udot_c against central
// finite differences along the closed-loop flow, the inner laws against their
// closed forms, names and gain validation.
#include <gtest/gtest.h>

#include "formtune/controllers/cascade.hpp"
#include "formtune/simulation/continuous_control.hpp"
#include "formtune/models/errors.hpp"

namespace formtune {
namespace {

struct Snapshot {
  FormationState x;
  Vec6 z_F;
  double t;
};

Snapshot test_snapshot() {
  Snapshot s;
  s.x.h << 10.5, 1.5, 9.5, 0.0, 11.5, -0.5;
  s.x.psi << 1.4, 1.7, 1.2;
  s.x.U << 0.3, 0.2, 0.25, -0.4, 0.35, 0.1;
  s.z_F << 0.1, -0.2, 0.05, 0.3, -0.1, 0.02;
  s.t = 7.0;
  return s;
}

/// The state moved by tau along the flow's tangent: h + tau J_R U, psi + tau w,
/// z_F + tau q~, and time t + tau.
Snapshot along_flow(const Snapshot& s, const Vec6& q_error, double tau, double a) {
  Snapshot m = s;
  m.x.h += tau * robot_point_velocities<double>(s.x.psi, s.x.U, a);
  for (int i = 0; i < 3; ++i) m.x.psi(i) += tau * s.x.U(2 * i + 1);
  m.z_F += tau * q_error;
  m.t += tau;
  return m;
}

class CascadeDerivativeTest : public ::testing::TestWithParam<std::string_view> {};

TEST_P(CascadeDerivativeTest, UdotCMatchesCentralDifferencesAlongTheFlow) {
  for (PathType path : {PathType::kCircle, PathType::kLemniscate}) {
    CascadeConfig config;
    config.kind = *parse_cascade_name(GetParam());
    const CascadeController controller(config);
    ReferenceSpec ref;
    ref.type = path;
    ref.rate_rad_per_s = 0.2;  // fast enough that qddot_d matters
    const Snapshot s = test_snapshot();
    ControlOutput out;
    step_continuous(controller, s.x, s.z_F, Vec6::Zero(), evaluate_reference(ref, s.t), out);
    ASSERT_EQ(out.degeneracy, FormationDegeneracy::kNone);

    const double eps = 1e-5;
    ControlOutput plus, minus;
    const Snapshot sp = along_flow(s, out.q_error, eps, config.a_m);
    const Snapshot sm = along_flow(s, out.q_error, -eps, config.a_m);
    controller.outer_double(sp.x, sp.z_F, evaluate_reference(ref, sp.t), plus);
    controller.outer_double(sm.x, sm.z_F, evaluate_reference(ref, sm.t), minus);
    const Vec6 fd = (plus.U_c - minus.U_c) / (2 * eps);
    // Truncation O(eps² U_c''') ~ 1e-9 here, rounding ~ 1e-16 |U_c| / eps ~ 1e-11.
    for (int k = 0; k < 6; ++k)
      EXPECT_NEAR(out.Udot_c(k), fd(k), 1e-6 * (1 + std::abs(fd(k)))) << GetParam() << " " << k;
    // The double and the Jet paths agree on U_c itself.
    ControlOutput plain;
    controller.outer_double(s.x, s.z_F, evaluate_reference(ref, s.t), plain);
    EXPECT_LT((plain.U_c - out.U_c).norm(), 1e-13);
  }
}

INSTANTIATE_TEST_SUITE_P(AllCascades, CascadeDerivativeTest, ::testing::ValuesIn(kCascadeNames),
                         [](const auto& info) {
                           std::string n(info.param);
                           for (char& c : n) c = c == '-' ? '_' : c;
                           return n;
                         });

TEST(CascadeTest, PdOuterLawDrivesQdotToTheDesiredRate) {
  // With U = U_c exactly, qdot = J J_R U_c = qdot_d + K1 q~ (eq. (5)).
  CascadeConfig config;
  config.kind = *parse_cascade_name("pd");
  const CascadeController controller(config);
  const Snapshot s = test_snapshot();
  ReferenceSpec ref;
  const ReferenceSample r = evaluate_reference(ref, s.t);
  ControlOutput out;
  controller.outer_double(s.x, s.z_F, r, out);
  const Vec6 qdot = formation_jacobian<double>(s.x.h) *
                    robot_point_velocities<double>(s.x.psi, out.U_c, config.a_m);
  const Vec6 expected = r.qdot_d + config.gains.k1.cwiseProduct(out.q_error);
  EXPECT_LT((qdot - expected).norm(), 1e-11);
}

TEST(CascadeTest, InnerLawsMatchTheirClosedForms) {
  CascadeConfig config;
  config.phi_model << 0.4, 0.3, -0.03, 1.0, -0.001, 0.98;
  const Vec6 U_c = (Vec6() << 0.5, 0.1, 0.4, -0.2, 0.3, 0.0).finished();
  const Vec6 Udot_c = (Vec6() << 0.01, -0.02, 0.03, 0.0, 0.1, -0.1).finished();
  const Vec6 U_r = (Vec6() << 0.45, 0.12, 0.2, -0.1, 0.3, 0.05).finished();
  const Vec6 z_V = (Vec6() << 0.02, -0.01, 0.0, 0.1, -0.05, 0.2).finished();
  const Phi& p = config.phi_model;

  config.kind = *parse_cascade_name("pd");
  EXPECT_EQ(CascadeController(config).inner(U_c, Udot_c, U_r, z_V), U_c);

  config.kind = *parse_cascade_name("pd-di");
  const Vec6 di = CascadeController(config).inner(U_c, Udot_c, U_r, z_V);
  // Robot 2, u channel: phi1 (udot_c + QD tanh(u_c - u)) - phi3 w² + phi4 u.
  const double u = U_r(2), w = U_r(3);
  EXPECT_NEAR(di(2), p(0) * (Udot_c(2) + 7.0 * std::tanh(U_c(2) - u)) - p(2) * w * w + p(3) * u,
              1e-15);
  EXPECT_NEAR(di(3), p(1) * (Udot_c(3) + 7.0 * std::tanh(U_c(3) - w)) + p(4) * u * w + p(5) * w,
              1e-15);

  config.kind = *parse_cascade_name("pd-smcv");
  const Vec6 smcv = CascadeController(config).inner(U_c, Udot_c, U_r, z_V);
  const double e = U_c(3) - w, sv = e + z_V(3);  // lambda_pV = lambda_iV = 1
  EXPECT_NEAR(smcv(3),
              p(1) * (e + Udot_c(3)) + p(4) * u * w + p(5) * w +
                  1.0 / p(1) * 1.5 * sv / (std::abs(sv) + 0.05),
              1e-15);
}

TEST(CascadeTest, SwitchFunctionsHaveTheirShapes) {
  CascadeConfig config;
  for (auto [name, at_width] :
       {std::pair{"sigmoid", 0.5}, {"tanh", std::tanh(1.0)}, {"sat", 1.0}, {"sign", 1.0}}) {
    config.gains.switch_function = *parse_switch_function(name);
    const CascadeController c(config);
    EXPECT_NEAR(c.switch_value(0.05, 0.05), at_width, 1e-15) << name;
    EXPECT_NEAR(c.switch_value(-0.05, 0.05), -at_width, 1e-15) << name;
  }
}

TEST(CascadeTest, SaturationClampsTheSentCommand) {
  CascadeConfig config;
  config.kind = *parse_cascade_name("pd");
  config.saturate = true;
  config.saturation = {0.5, 1.0};
  const Vec6 U_c = (Vec6() << 0.7, -3.0, -0.9, 0.2, 0.1, 1.5).finished();
  const Vec6 sent = CascadeController(config).inner(U_c, Vec6::Zero(), Vec6::Zero(), Vec6::Zero());
  EXPECT_EQ(sent, (Vec6() << 0.5, -1.0, -0.5, 0.2, 0.1, 1.0).finished());
}

TEST(CascadeTest, NamesRoundTrip) {
  for (auto name : kCascadeNames) EXPECT_EQ(cascade_name(*parse_cascade_name(name)), name);
  EXPECT_FALSE(parse_cascade_name("pid"));
}

TEST(CascadeTest, NonPositiveGainIsRefusedWithItsName) {
  CascadeConfig config;
  config.gains.kV(1) = -1.0;
  try {
    CascadeController c(config);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("kV"), std::string::npos) << e.what();
  }
}

TEST(CascadeTest, SingularJacobianIsReportedNotNaN) {
  CascadeConfig config;
  const CascadeController controller(config);
  FormationState x;
  x.h << 0, 0, 1, 0, 2, 1e-9;  // nearly collinear
  ControlOutput out;
  step_continuous(controller, x, Vec6::Zero(), Vec6::Zero(), evaluate_reference(ReferenceSpec{}, 0),
                  out);
  EXPECT_EQ(out.degeneracy, FormationDegeneracy::kCollinear);
}

}  // namespace
}  // namespace formtune
