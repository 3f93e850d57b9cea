// The fixed-size vector and matrix operations of the continuous mode
// (simulation/detail/fixed_size_ops.hpp) against SUNDIALS' serial and dense ones:
// every operation, every special case of N_VLinearSum (a, b in {1, -1, equal,
// opposite, other}, outputs aliasing inputs), on random data with zeros,
// negatives and widely spread magnitudes, must give the same bits; clones
// inherit the operations; other lengths keep SUNDIALS' own.
#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/simulation/detail/fixed_size_ops.hpp"

namespace formtune::detail {
namespace {

struct Context {
  Context() { SUNContext_Create(nullptr, &ctx); }
  ~Context() { SUNContext_Free(&ctx); }
  SUNContext ctx = nullptr;
};

/// One vector of each kind with the same data.
struct Pair {
  Pair(int n, SUNContext ctx) : stock(N_VNew_Serial(n, ctx)), fixed(N_VNew_Serial(n, ctx)) {
    installed = use_fixed_size_vector_ops(fixed);
  }
  ~Pair() {
    N_VDestroy(stock);
    N_VDestroy(fixed);
  }
  void fill(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uniform_int_distribution<int> e(-12, 6);
    const int n = static_cast<int>(N_VGetLength(stock));
    for (int i = 0; i < n; ++i) {
      const double v = i % 7 == 3 ? 0.0 : u(rng) * std::ldexp(1.0, 3 * e(rng));
      NV_Ith_S(stock, i) = v;
      NV_Ith_S(fixed, i) = v;
    }
  }
  bool same() const {
    return std::memcmp(N_VGetArrayPointer(stock), N_VGetArrayPointer(fixed),
                       sizeof(double) * N_VGetLength(stock)) == 0;
  }
  N_Vector stock, fixed;
  bool installed = false;
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

class FixedSizeVectorOps : public ::testing::TestWithParam<int> {};

TEST_P(FixedSizeVectorOps, GiveTheBitsOfTheSerialOperations) {
  const int n = GetParam();
  Context c;
  Pair x(n, c.ctx), y(n, c.ctx), z(n, c.ctx), w(n, c.ctx);
  ASSERT_TRUE(x.installed && y.installed && z.installed && w.installed);
  std::mt19937_64 rng(n);
  const std::vector<double> factors = {1.0, -1.0, 0.5, -0.5, 2.75, 0.0, -3.0e-7};
  int checked = 0;
  for (int trial = 0; trial < 20; ++trial) {
    for (const double a : factors)
      for (const double b : factors) {
        // z = a x + b y, then the aliased forms y <- a x + y and x <- x + b y.
        for (int alias = 0; alias < 3; ++alias) {
          x.fill(rng), y.fill(rng), z.fill(rng);
          const double bb = alias == 1 ? 1.0 : b, aa = alias == 2 ? 1.0 : a;
          N_Vector zs = alias == 0 ? z.stock : alias == 1 ? y.stock : x.stock;
          N_Vector zf = alias == 0 ? z.fixed : alias == 1 ? y.fixed : x.fixed;
          N_VLinearSum(aa, x.stock, bb, y.stock, zs);
          N_VLinearSum(aa, x.fixed, bb, y.fixed, zf);
          ASSERT_TRUE(x.same() && y.same() && z.same()) << "a " << aa << " b " << bb;
          ++checked;
        }
      }
    for (const double a : factors) {
      x.fill(rng), z.fill(rng);
      N_VScale(a, x.stock, z.stock);
      N_VScale(a, x.fixed, z.fixed);
      ASSERT_TRUE(z.same()) << "scale " << a;
      N_VScale(a, x.stock, x.stock);
      N_VScale(a, x.fixed, x.fixed);
      ASSERT_TRUE(x.same()) << "scale in place " << a;
      N_VConst(a, z.stock);
      N_VConst(a, z.fixed);
      ASSERT_TRUE(z.same());
      N_VAddConst(x.stock, a, z.stock);
      N_VAddConst(x.fixed, a, z.fixed);
      ASSERT_TRUE(z.same());
      N_VCompare(std::fabs(a), x.stock, z.stock);
      N_VCompare(std::fabs(a), x.fixed, z.fixed);
      ASSERT_TRUE(z.same());
    }
    x.fill(rng), y.fill(rng), w.fill(rng);
    N_VProd(x.stock, y.stock, z.stock);
    N_VProd(x.fixed, y.fixed, z.fixed);
    ASSERT_TRUE(z.same());
    N_VDiv(x.stock, w.stock, z.stock);
    N_VDiv(x.fixed, w.fixed, z.fixed);
    ASSERT_TRUE(z.same());  // 0/0 and x/0 included: the same NaN and infinities
    N_VAbs(x.stock, z.stock);
    N_VAbs(x.fixed, z.fixed);
    ASSERT_TRUE(z.same());
    N_VInv(w.stock, z.stock);
    N_VInv(w.fixed, z.fixed);
    ASSERT_TRUE(z.same());
    EXPECT_TRUE(same_bits(N_VWrmsNorm(x.stock, y.stock), N_VWrmsNorm(x.fixed, y.fixed)));
    EXPECT_TRUE(same_bits(N_VMaxNorm(x.stock), N_VMaxNorm(x.fixed)));
    EXPECT_TRUE(same_bits(N_VMin(x.stock), N_VMin(x.fixed)));
    EXPECT_TRUE(same_bits(N_VWSqrSumLocal(x.stock, y.stock), N_VWSqrSumLocal(x.fixed, y.fixed)));
  }
  EXPECT_EQ(checked, 20 * 7 * 7 * 3);
}

INSTANTIATE_TEST_SUITE_P(LoopAndQuadratures, FixedSizeVectorOps,
                         ::testing::Values(kLoopStates, kQuadratures));

TEST(FixedSizeVectorOps, ClonesInheritThemAndOtherLengthsKeepSundials) {
  Context c;
  N_Vector v = N_VNew_Serial(kLoopStates, c.ctx);
  N_Vector other = N_VNew_Serial(kLoopStates + 1, c.ctx);
  N_Vector stock = N_VNew_Serial(kLoopStates, c.ctx);
  ASSERT_TRUE(use_fixed_size_vector_ops(v));
  EXPECT_FALSE(use_fixed_size_vector_ops(other));
  N_Vector clone = N_VClone(v);
  EXPECT_EQ(clone->ops->nvlinearsum, v->ops->nvlinearsum);
  EXPECT_NE(v->ops->nvlinearsum, stock->ops->nvlinearsum);
  EXPECT_EQ(other->ops->nvlinearsum, stock->ops->nvlinearsum);
  for (N_Vector x : {v, other, stock, clone}) N_VDestroy(x);
}

TEST(FixedSizeMatrixOps, GiveTheBitsOfTheDenseOperationsAndClonesInheritThem) {
  Context c;
  constexpr int n = kLoopStates;
  SUNMatrix stock = SUNDenseMatrix(n, n, c.ctx), fixed = SUNDenseMatrix(n, n, c.ctx);
  ASSERT_TRUE(use_fixed_size_matrix_ops(fixed));
  SUNMatrix stock_copy = SUNMatClone(stock), fixed_copy = SUNMatClone(fixed);
  EXPECT_EQ(fixed_copy->ops->scaleaddi, fixed->ops->scaleaddi);
  EXPECT_NE(stock_copy->ops->scaleaddi, fixed->ops->scaleaddi);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  auto same = [&](SUNMatrix a, SUNMatrix b) {
    return std::memcmp(SUNDenseMatrix_Data(a), SUNDenseMatrix_Data(b), sizeof(double) * n * n) == 0;
  };
  for (const double gamma : {-0.1, -3.7e-4, 1.0, 0.0}) {
    for (int k = 0; k < n * n; ++k)
      SUNDenseMatrix_Data(stock)[k] = SUNDenseMatrix_Data(fixed)[k] = k % 5 ? u(rng) : 0.0;
    ASSERT_EQ(SUNMatCopy(stock, stock_copy), 0);
    ASSERT_EQ(SUNMatCopy(fixed, fixed_copy), 0);
    EXPECT_TRUE(same(stock_copy, fixed_copy));
    ASSERT_EQ(SUNMatScaleAddI(gamma, stock), 0);
    ASSERT_EQ(SUNMatScaleAddI(gamma, fixed), 0);
    EXPECT_TRUE(same(stock, fixed)) << gamma;
    ASSERT_EQ(SUNMatCopy(fixed_copy, fixed), 0);  // the saved Jacobian back
    EXPECT_TRUE(same(fixed, stock_copy));
  }
  ASSERT_EQ(SUNMatZero(fixed), 0);
  for (int k = 0; k < n * n; ++k) ASSERT_EQ(SUNDenseMatrix_Data(fixed)[k], 0.0);
  SUNMatrix small = SUNDenseMatrix(3, 3, c.ctx);
  EXPECT_FALSE(use_fixed_size_matrix_ops(small));
  for (SUNMatrix m : {stock, fixed, stock_copy, fixed_copy, small}) SUNMatDestroy(m);
}

}  // namespace
}  // namespace formtune::detail
