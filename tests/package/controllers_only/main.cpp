// One sample of the paper's pd-smcv cascade at the paper-exp1 start: prints
// the six commands, so the test sees that the program links and runs.
#include <cstdio>

#include "formtune/controllers/sampled_controller.hpp"
#include "formtune/version.hpp"

int main() {
  using namespace formtune;
  CascadeConfig config;  // pd-smcv, the paper's gains, a = 0.2, phi_model = the paper's
  SampledController controller(config, 0.1);
  std::array<RobotState, 3> robots;
  robots[0] << 10.5, 1.5, 1.5707963267948966, 0.0, 0.0;
  robots[1] << 9.5, 0.0, 1.5707963267948966, 0.0, 0.0;
  robots[2] << 11.5, -0.5, 1.5707963267948966, 0.0, 0.0;
  const ControlOutput& out = controller.step(0.0, robots, evaluate_reference(ReferenceSpec{}, 0.0));
  if (!controller.ok()) return 1;
  std::printf("formtune %s U_ref", FORMTUNE_VERSION);
  for (int k = 0; k < 6; ++k) std::printf(" %.17g", out.U_ref(k));
  std::printf("\n");
  return 0;
}
