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

using detail::VectorMathKernel;

Vec6 tanh_with(const VectorMathKernel& kernel, const Vec6& x) {
  Vec6 y;
  kernel.tanh6(x.data(), y.data());
  return y;
}

void sin_cos_with(const VectorMathKernel& kernel, const Eigen::Vector3d& x, Eigen::Vector3d& s,
                  Eigen::Vector3d& c) {
  kernel.sin_cos3(x.data(), s.data(), c.data());
}

TEST(VectorMath, TheFunctionsUseTheFirstKernelAndTheScalarOneIsAlwaysThere) {
  const auto kernels = detail::vector_math_kernels();
  ASSERT_FALSE(kernels.empty());
  EXPECT_STREQ(kernels.front().name, vector_math_implementation());
  EXPECT_STREQ(kernels.back().name, "std");
  Vec6 x;
  x << 0.3, -1.2, 2.5, 1e-9, -7.0, 0.0;
  EXPECT_EQ(tanh_each(x), tanh_with(kernels.front(), x));
  Eigen::Vector3d s, c, s0, c0;
  sin_cos_each(x.head<3>(), s, c);
  sin_cos_with(kernels.front(), x.head<3>(), s0, c0);
  EXPECT_EQ(s, s0);
  EXPECT_EQ(c, c0);
}

// Every kernel this CPU can run (AVX2, SSE, scalar) meets the same contract:
// a CPU without AVX2 runs the SSE kernels, one without libmvec the scalar.
class EveryKernel : public ::testing::TestWithParam<std::size_t> {
 protected:
  const VectorMathKernel& kernel() const { return detail::vector_math_kernels()[GetParam()]; }
};

TEST_P(EveryKernel, TanhIsWithinFourUlpsEverywhere) {
  const std::vector<double> v = spread(60000, 6);
  double worst = 0.0;
  for (std::size_t n = 0; n + 6 <= v.size(); n += 6) {
    const Vec6 x = Eigen::Map<const Vec6>(v.data() + n);
    const Vec6 t = tanh_with(kernel(), x);
    for (int k = 0; k < 6; ++k) worst = std::max(worst, ulps(t(k), std::tanh((long double)x(k))));
  }
  EXPECT_LE(worst, kMaxUlps) << kernel().name;
}

TEST_P(EveryKernel, TanhKeepsTheLimitsAndTheSign) {
  const double inf = std::numeric_limits<double>::infinity();
  Vec6 x;
  x << 0.0, -0.0, 40.0, -40.0, inf, -inf;
  const Vec6 t = tanh_with(kernel(), x);
  EXPECT_EQ(t(0), 0.0);
  EXPECT_TRUE(std::signbit(t(1)));
  EXPECT_EQ(t(2), 1.0);
  EXPECT_EQ(t(3), -1.0);
  EXPECT_EQ(t(4), 1.0);
  EXPECT_EQ(t(5), -1.0);
  for (int k = 0; k < 6; ++k) {
    Vec6 with_nan = x;
    with_nan(k) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(std::isnan(tanh_with(kernel(), with_nan)(k))) << k;
  }
}

TEST_P(EveryKernel, SinCosIsWithinFourUlpsForHeadings) {
  // Headings are not wrapped: a long run turns them by hundreds of radians.
  const std::vector<double> v = spread(30000, 10);
  double worst = 0.0;
  for (std::size_t n = 0; n + 3 <= v.size(); n += 3) {
    const Eigen::Vector3d x(v[n], v[n + 1], v[n + 2]);
    Eigen::Vector3d s, c;
    sin_cos_with(kernel(), x, s, c);
    for (int k = 0; k < 3; ++k) {
      worst = std::max(worst, ulps(s(k), std::sin((long double)x(k))));
      worst = std::max(worst, ulps(c(k), std::cos((long double)x(k))));
    }
  }
  EXPECT_LE(worst, kMaxUlps) << kernel().name;
}

TEST_P(EveryKernel, EveryComponentGoesThroughTheSameKernel) {
  // The same value gives the same bits in any position, so robots with the
  // same state get the same command.
  const std::vector<double> v = spread(600, 3);
  for (std::size_t n = 0; n + 6 <= v.size(); n += 6) {
    const Vec6 x = Eigen::Map<const Vec6>(v.data() + n);
    const Vec6 t = tanh_with(kernel(), x);
    EXPECT_EQ(tanh_with(kernel(), x.reverse()), t.reverse().eval());
    Eigen::Vector3d s, c, s_rotated, c_rotated;
    sin_cos_with(kernel(), x.head<3>(), s, c);
    sin_cos_with(kernel(), Eigen::Vector3d(x(1), x(2), x(0)), s_rotated, c_rotated);
    EXPECT_EQ(s_rotated, Eigen::Vector3d(s(1), s(2), s(0)));
    EXPECT_EQ(c_rotated, Eigen::Vector3d(c(1), c(2), c(0)));
  }
}

INSTANTIATE_TEST_SUITE_P(Kernels, EveryKernel,
                         ::testing::Range<std::size_t>(0, detail::vector_math_kernels().size()),
                         [](const ::testing::TestParamInfo<std::size_t>& info) {
                           std::string name = detail::vector_math_kernels()[info.param].name;
                           for (char& ch : name)
                             if (ch == '-') ch = '_';
                           return name;
                         });

TEST(VectorMath, OnDualNumbersTheValuesAreTheDoubleOnesAndThePartsCeres) {
  using J = ceres::Jet<double, 2>;
  const double psi[3] = {0.4, 2.9, -13.0};
  J psi_j[3], s_j[3], c_j[3];
  for (int i = 0; i < 3; ++i) {
    psi_j[i] = J(psi[i]);
    psi_j[i].v << 1.0 + i, -0.5 * i;
  }
  double s[3], c[3];
  sin_cos_each(psi, s, c);
  sin_cos_each(psi_j, s_j, c_j);
  Vec6T<J> x;
  for (int k = 0; k < 6; ++k) {
    x(k) = J(0.7 * k - 2.0);
    x(k).v << 0.3 * k, 1.0;
  }
  const Vec6T<J> t_j = tanh_each<J>(x);
  const Vec6 t = tanh_each(Vec6(x.unaryExpr([](const J& e) { return e.a; })));
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(s_j[i].a, s[i]);
    EXPECT_EQ(c_j[i].a, c[i]);
    for (int d = 0; d < 2; ++d) {
      EXPECT_NEAR(s_j[i].v(d), ceres::sin(psi_j[i]).v(d), 1e-15) << i;
      EXPECT_NEAR(c_j[i].v(d), ceres::cos(psi_j[i]).v(d), 1e-15) << i;
    }
  }
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(t_j(k).a, t(k));
    for (int d = 0; d < 2; ++d) EXPECT_NEAR(t_j(k).v(d), ceres::tanh(x(k)).v(d), 1e-15) << k;
  }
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
