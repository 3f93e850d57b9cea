// The output-error segment cost (segment_cost.hpp): its residuals are the
// model code's (rk4_interval) bit for bit, and its hand-written Jacobian is
// Ceres' automatic differentiation of that code, for both segment kinds, every
// loss, several RK4 substeps per interval and uneven intervals.
#include "formtune/tuning/identification/segment_cost.hpp"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "formtune/tuning/identification/log_integrator.hpp"
#include "fixtures/test_logs.hpp"

namespace formtune::identification::detail {
namespace {

// The reference: the residuals written over the scalar type with the model's
// own integrator, differentiated by Ceres.
struct Reference {
  const PreparedLog* p;
  std::size_t a, b;
  Weights wt;
  Loss loss;
  double c, continuity;  // continuity 0: the segment ends the log
  template <typename T>
  bool operator()(T const* const* blocks, T* r) const {
    PhiT<T> phi;
    for (int i = 0; i < 6; ++i) phi(i) = blocks[i][0];
    VelocityT<T> x(blocks[6][0], blocks[6][1]);
    const IdentificationLog& log = *p->log;
    for (std::size_t k = a; k < b; ++k, r += 2) {
      r[0] = robustify<T>((x(0) - log.u[k]) * wt.u, loss, c);
      r[1] = robustify<T>((x(1) - log.w[k]) * wt.w, loss, c);
      x = rk4_interval<T, T>(phi, x, log.u_ref[k], log.w_ref[k], p->dt[k], p->substeps[k]);
    }
    if (continuity > 0.0) {
      r[0] = (x(0) - blocks[7][0]) * (wt.u * continuity);
      r[1] = (x(1) - blocks[7][1]) * (wt.w * continuity);
    } else {
      r[0] = robustify<T>((x(0) - log.u[b]) * wt.u, loss, c);
      r[1] = robustify<T>((x(1) - log.w[b]) * wt.w, loss, c);
    }
    return true;
  }
};

struct Case {
  Loss loss;
  double continuity;
};

class SegmentCostTest : public ::testing::TestWithParam<Case> {};

TEST_P(SegmentCostTest, ResidualsAreTheModelCodesAndTheJacobianIsItsDerivative) {
  const Case c = GetParam();
  IdentificationLog log = testing::make_log(phi_sets::pioneer3dx(), 0.02, 11, Signal::kPrbs, 20.0);
  // Uneven intervals: every third sample moved by a third of a period.
  for (std::size_t k = 1; k + 1 < log.size(); k += 3) log.t[k] += 0.3 * (log.t[k + 1] - log.t[k]);
  PreparedLog p(log);
  p.size_substeps(0.007);  // 2 or 3 substeps per 0.02 s interval
  ASSERT_GT(*std::max_element(p.substeps.begin(), p.substeps.end()), 1);
  const std::size_t a = 40, b = 700;
  const Weights wt{1.0 / 0.02, 1.0 / 0.03};
  const double scale = 1.5;  // the robust losses bend many residuals at this scale

  const Phi paper = phi_sets::paper();
  std::vector<double> phi(paper.data(), paper.data() + 6);
  phi[2] = 0.05;  // a coupling large enough to matter
  std::vector<double> s{log.u[a] + 0.01, log.w[a] - 0.02}, next{0.1, -0.2};
  std::vector<const double*> blocks;
  for (double& v : phi) blocks.push_back(&v);
  blocks.push_back(s.data());
  if (c.continuity > 0.0) blocks.push_back(next.data());

  const SegmentCost cost(p, a, b, wt, c.loss, scale, c.continuity);
  const Reference functor{&p, a, b, wt, c.loss, scale, c.continuity};
  auto* ref = new ceres::DynamicAutoDiffCostFunction<Reference, 4>(new Reference(functor));
  for (int i = 0; i < 6; ++i) ref->AddParameterBlock(1);
  ref->AddParameterBlock(2);
  if (c.continuity > 0.0) ref->AddParameterBlock(2);
  ref->SetNumResiduals(cost.num_residuals());
  const std::unique_ptr<ceres::CostFunction> reference(ref);
  ASSERT_EQ(cost.parameter_block_sizes(), reference->parameter_block_sizes());

  const int n = cost.num_residuals();
  const std::size_t nb = blocks.size();
  std::vector<std::vector<double>> jac(nb), jac_ref(nb);
  std::vector<double*> jp(nb), jp_ref(nb);
  for (std::size_t i = 0; i < nb; ++i) {
    jac[i].assign(n * cost.parameter_block_sizes()[i], 7.0);  // stale values must be overwritten
    jac_ref[i].resize(jac[i].size());
    jp[i] = jac[i].data();
    jp_ref[i] = jac_ref[i].data();
  }
  // The residual values against the model code in double (Jets divide through
  // a reciprocal, so the Jet values are not those of the double code).
  std::vector<double> r(n), r_ref(n), r_model(n), r_only(n);
  ASSERT_TRUE(cost.Evaluate(blocks.data(), r.data(), jp.data()));
  ASSERT_TRUE(reference->Evaluate(blocks.data(), r_ref.data(), jp_ref.data()));
  ASSERT_TRUE(functor(blocks.data(), r_model.data()));
  ASSERT_TRUE(cost.Evaluate(blocks.data(), r_only.data(), nullptr));
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(r[i], r_model[i]) << "residual " << i;
    ASSERT_NEAR(r[i], r_ref[i], 1e-12 * std::max(1.0, std::abs(r[i]))) << "residual " << i;
    ASSERT_EQ(r_only[i], r[i]) << "residual " << i << " without the Jacobian";
  }
  int bent = 0;
  for (int i = 0; i < n; ++i) bent += std::abs(r[i]) > scale;
  if (c.loss != Loss::kNone) {
    EXPECT_GT(bent, 20);
  }
  // Per block column, relative to its largest entry: the two differ only in the
  // order of the operations, over 660 intervals of error propagation.
  for (std::size_t i = 0; i < nb; ++i) {
    const int width = cost.parameter_block_sizes()[i];
    for (int col = 0; col < width; ++col) {
      double largest = 0.0, worst = 0.0;
      for (int row = 0; row < n; ++row)
        largest = std::max(largest, std::abs(jac_ref[i][row * width + col]));
      ASSERT_GT(largest, 0.0) << "block " << i << " column " << col;
      for (int row = 0; row < n; ++row)
        worst =
            std::max(worst, std::abs(jac[i][row * width + col] - jac_ref[i][row * width + col]));
      EXPECT_LT(worst, 1e-11 * largest) << "block " << i << " column " << col;
    }
  }
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  static const char* const loss[] = {"none", "huber", "cauchy"};
  return std::string(loss[static_cast<int>(info.param.loss)]) +
         (info.param.continuity > 0.0 ? "_shooting" : "_final");
}

INSTANTIATE_TEST_SUITE_P(LossesAndSegments, SegmentCostTest,
                         ::testing::Values(Case{Loss::kNone, 0.0}, Case{Loss::kNone, 10.0},
                                           Case{Loss::kHuber, 0.0}, Case{Loss::kHuber, 10.0},
                                           Case{Loss::kCauchy, 0.0}, Case{Loss::kCauchy, 10.0}),
                         case_name);

}  // namespace
}  // namespace formtune::identification::detail
