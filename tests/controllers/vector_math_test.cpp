// The control step's vector sin, cos and tanh (controllers/vector_math.hpp)
// against long-double references, and the cascade's use of them on dual
// numbers (the gradient's pass keeps the simulator's values).
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "formtune/controllers/cascade.hpp"
#include "formtune/controllers/vector_math.hpp"

namespace formtune {
namespace {

/// |computed - exact| in units of the last place of the exact value.
double ulps(double computed, long double exact) {
  const double rounded = static_cast<double>(exact);
  const double ulp = std::nextafter(std::abs(rounded), std::numeric_limits<double>::infinity()) -
                     std::abs(rounded);
  return static_cast<double>(std::abs(static_cast<long double>(computed) - exact)) / ulp;
}

/// Values from 2^-40 to 2^exponent_max in magnitude, both signs.
std::vector<double> spread(int count, int exponent_max) {
  std::mt19937_64 random(20261221);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-40, exponent_max);
  std::vector<double> v(count);
  for (double& x : v) x = std::ldexp(mantissa(random), exponent(random));
  return v;
}

// libmvec documents at most 4 ulp for tanh, sin and cos; glibc's scalar
// functions (the fallback) 1-2. A wrong lane, a dropped sign or a wrong
// function is off by far more.
constexpr double kMaxUlps = 4.0;

TEST(VectorMath, TanhEachIsWithinFourUlpsEverywhere) {
  const std::vector<double> v = spread(60000, 6);
  double worst = 0.0;
  for (std::size_t n = 0; n + 6 <= v.size(); n += 6) {
    const Vec6 x = Eigen::Map<const Vec6>(v.data() + n);
    const Vec6 t = tanh_each(x);
    for (int k = 0; k < 6; ++k) worst = std::max(worst, ulps(t(k), std::tanh((long double)x(k))));
  }
  EXPECT_LE(worst, kMaxUlps) << vector_math_implementation();
}

TEST(VectorMath, TanhEachKeepsTheLimitsAndTheSign) {
  const double inf = std::numeric_limits<double>::infinity();
  Vec6 x;
  x << 0.0, -0.0, 40.0, -40.0, inf, -inf;
  const Vec6 t = tanh_each(x);
  EXPECT_EQ(t(0), 0.0);
  EXPECT_TRUE(std::signbit(t(1)));
  EXPECT_EQ(t(2), 1.0);
  EXPECT_EQ(t(3), -1.0);
  EXPECT_EQ(t(4), 1.0);
  EXPECT_EQ(t(5), -1.0);
  x(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(tanh_each(x)(0)));
}

TEST(VectorMath, SinCosEachIsWithinFourUlpsForHeadings) {
  // Headings are not wrapped: a long run turns them by hundreds of radians.
  const std::vector<double> v = spread(30000, 10);
  double worst = 0.0;
  for (std::size_t n = 0; n + 3 <= v.size(); n += 3) {
    const Eigen::Vector3d x(v[n], v[n + 1], v[n + 2]);
    Eigen::Vector3d s, c;
    sin_cos_each(x, s, c);
    for (int k = 0; k < 3; ++k) {
      worst = std::max(worst, ulps(s(k), std::sin((long double)x(k))));
      worst = std::max(worst, ulps(c(k), std::cos((long double)x(k))));
    }
  }
  EXPECT_LE(worst, kMaxUlps) << vector_math_implementation();
}

TEST(VectorMath, EveryComponentGoesThroughTheSameKernel) {
  // The same value gives the same bits in any position, so robots with the
  // same state get the same command.
  const std::vector<double> v = spread(600, 3);
  for (std::size_t n = 0; n + 6 <= v.size(); n += 6) {
    Vec6 x = Eigen::Map<const Vec6>(v.data() + n);
    const Vec6 t = tanh_each(x);
    Vec6 reversed = x.reverse();
    EXPECT_EQ(tanh_each(reversed), t.reverse().eval());
    Eigen::Vector3d s, c, s_rotated, c_rotated;
    sin_cos_each(x.head<3>(), s, c);
    sin_cos_each(Eigen::Vector3d(x(1), x(2), x(0)), s_rotated, c_rotated);
    EXPECT_EQ(s_rotated, Eigen::Vector3d(s(1), s(2), s(0)));
    EXPECT_EQ(c_rotated, Eigen::Vector3d(c(1), c(2), c(0)));
  }
  const std::string name = vector_math_implementation();
  EXPECT_TRUE(name == "libmvec-avx2" || name == "libmvec-sse" || name == "std") << name;
}

TEST(VectorMath, TheDirectInverseLawOnDualNumbersKeepsItsValues) {
  // inner_law on a Jet: the values are the double law's bit for bit, the
  // derivative is that of Ceres's own tanh, d tanh(p) = (1 - tanh^2 p) dp.
  CascadeConfig config;
  config.kind = *parse_cascade_name("pd-di");
  const CascadeController controller(config);
  using J = ceres::Jet<double, 2>;
  Vec6 U_c, Udot_c, U_r;
  U_c << 0.3, -0.2, 0.1, 0.05, 0.25, 0.4;
  Udot_c << 0.01, 0.02, -0.03, 0.0, 0.01, -0.02;
  U_r << 0.1, 0.02, 0.12, -0.01, 0.09, 0.03;
  Vec6T<J> U_c_j, Udot_c_j, U_r_j, z_V_j;
  for (int k = 0; k < 6; ++k) {
    U_c_j(k) = J(U_c(k), 0);  // direction 0: U_c
    U_r_j(k) = J(U_r(k), 1);  // direction 1: U_r
    Udot_c_j(k) = J(Udot_c(k));
    z_V_j(k) = J(0.0);
  }
  const Vec6 u =
      controller.inner_law<double>(config.gains, U_c, Udot_c, U_r, Vec6::Zero(), nullptr);
  const Vec6T<J> u_j =
      controller.inner_law<J>(config.gains, U_c_j, Udot_c_j, U_r_j, z_V_j, nullptr);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(u_j(k).a, u(k)) << k;
    // Reference derivative: the same law, eq. (11), with Ceres's tanh of the Jet.
    const int i = k / 2, c = k % 2;
    const J p = U_c_j(k) - U_r_j(k);
    const VelocityT<J> eta =
        eta_term<J>(config.phi_model.cast<J>(), U_r_j(2 * i), U_r_j(2 * i + 1));
    const J reference =
        config.phi_model(c) * (Udot_c_j(k) + config.gains.QD(c) * ceres::tanh(p)) + eta(c);
    EXPECT_NEAR(u_j(k).v(0), reference.v(0), 1e-14) << k;
    EXPECT_NEAR(u_j(k).v(1), reference.v(1), 1e-14) << k;
  }
}

}  // namespace
}  // namespace formtune
