// The control step allocates no memory (STYLE.md §11): every global
// operator new in this binary is counted.
#include <gtest/gtest.h>

#include "formtune/controllers/cascade.hpp"
#include "formtune/simulation/continuous_control.hpp"

#include "allocation_counter.hpp"

namespace formtune {
namespace {

TEST(ControlStepAllocationTest, NoCascadeAllocatesInItsStep) {
  for (auto name : kCascadeNames) {
    CascadeConfig config;
    config.kind = *parse_cascade_name(name);
    config.saturate = true;
    config.saturation = {0.75, 1.745};
    const CascadeController controller(config);
    FormationState x;
    x.h << 10.5, 1.5, 9.5, 0.0, 11.5, -0.5;
    x.psi << 1.5, 1.6, 1.4;
    x.U << 0.1, 0.0, 0.2, 0.1, 0.0, -0.1;
    const ReferenceSpec ref;
    ControlOutput out;
    const long before = testing::allocations();
    for (int k = 0; k < 100; ++k) {
      const ReferenceSample r = evaluate_reference(ref, 0.1 * k);
      step_continuous(controller, x, Vec6::Constant(0.01), Vec6::Constant(0.02), r, out);
      controller.outer_double(x, Vec6::Constant(0.01), r, out);
      out.U_ref = controller.inner(out.U_c, out.Udot_c, x.U, Vec6::Zero());
    }
    EXPECT_EQ(testing::allocations() - before, 0) << name;
    EXPECT_TRUE(out.U_ref.allFinite());
  }
}

TEST(ControlStepAllocationTest, TheCounterSeesAllocations) {
  const long before = testing::allocations();
  auto* p = new std::vector<double>(10);
  delete p;
  EXPECT_GE(testing::allocations() - before, 2);
}

}  // namespace
}  // namespace formtune
