// The output-error residuals of a log segment without a command dead time, with
// their exact Jacobian by hand-written forward sensitivities of the RK4 map
// (internal to formtune::identification).
//
// Why not ceres::AutoDiffCostFunction, as the dead-time segments use: the
// segment's state (u, w) depends on the six phi and the two start states only,
// and each right-hand side's derivative is sparse (udot depends on phi1, phi3,
// phi4, wdot on phi2, phi5, phi6). Jets of 8 (10 with the next segment's start,
// which only the continuity residual sees) carry every direction through every
// operation, divisions included; the sensitivities here carry a 2 × 8 matrix
// through the 2 × 2 state Jacobian. Measured on the 10 min / 100 Hz benchmark
// log (build/formtune_bench --benchmark_filter=IdentifyOutputError):
// reports/benchmarks/README.md, "Identification".
//
// The residual values are computed with the same expressions, in the same
// order, as rk4_interval and velocity_dynamics (log_integrator.hpp,
// models/robot.hpp), so they are bit for bit the values the model code gives;
// tests/tuning/identification/segment_cost_test.cpp compares the Jacobian with
// Ceres' automatic differentiation of rk4_interval.
#pragma once

#include <ceres/ceres.h>

#include <cstddef>

#include "formtune/tuning/identification/residuals.hpp"

namespace formtune::identification::detail {

// Samples [a, b] of a log simulated from the state block s (u, w at sample a)
// under the phi blocks (six of size 1). Residuals: measurement residuals on
// samples a .. b-1 (normalized, robustified), then
//  - with continuity_weight > 0 (multiple shooting, a parameter block `next`
//    of size 2 follows s): the weighted continuity residual x(t_b) - next;
//  - otherwise (the segment ends the log): the measurement residual at b.
class SegmentCost final : public ceres::CostFunction {
 public:
  SegmentCost(const PreparedLog& log, std::size_t a, std::size_t b, const Weights& weights,
              Loss loss, double loss_scale, double continuity_weight);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  const PreparedLog* log_;
  std::size_t a_, b_;
  Weights weights_;
  Loss loss_;
  double loss_scale_;
  double continuity_weight_;  // 0: the segment ends the log
};

}  // namespace formtune::identification::detail
