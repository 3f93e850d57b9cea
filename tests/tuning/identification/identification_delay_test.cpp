// Command dead time: the delayed simulation against a shifted-command run, the
// joint estimate of phi and the delay, zero delay not mistaken for a positive one.
#include <gtest/gtest.h>

#include <cmath>

#include "formtune/models/errors.hpp"
#include "formtune/tuning/identification/excitation.hpp"
#include "formtune/tuning/identification/identification.hpp"
#include "fixtures/test_logs.hpp"

namespace formtune::identification {
namespace {

IdentificationLog delayed_log(const Phi& phi, double noise, std::uint64_t seed, double delay_s,
                              double duration_s = 120.0) {
  ExcitationSettings o;
  o.duration_s = duration_s;
  o.noise_u = o.noise_w = noise;
  o.seed = seed;
  o.delay_s = delay_s;
  return excite(phi, make_commands(o), o);
}

TEST(Delay, DelayedSimulationEqualsTheShiftedCommandsOnAUniformLog) {
  // A dead time of 6 samples on a 50 Hz log is a shift of the command column by
  // 6 rows (the first command held before): the two simulations must agree to
  // rounding, and both match excite's "true" robot to the RK4 error.
  const Phi phi = phi_sets::pioneer3dx();
  const IdentificationLog log = delayed_log(phi, 0.0, 4, 0.12, 30.0);
  const auto direct = simulate_log(phi, log, Velocity::Zero(), 1e-3, 0.12);
  const auto shifted = simulate_log(phi, delay_commands(log, 0.12), Velocity::Zero(), 1e-3, 0.0);
  double worst_shift = 0.0, worst_truth = 0.0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    worst_shift = std::max(worst_shift, (direct[k] - shifted[k]).cwiseAbs().maxCoeff());
    worst_truth = std::max(
        {worst_truth, std::abs(direct[k](0) - log.u[k]), std::abs(direct[k](1) - log.w[k])});
  }
  EXPECT_LT(worst_shift, 1e-12);
  EXPECT_LT(worst_truth, 1e-10);  // both RK4 at 1 ms substeps: the integration error
  // A dead time between samples splits each interval; excite and the fit's
  // integrator place the change at the same time.
  const IdentificationLog odd = delayed_log(phi, 0.0, 4, 0.137, 30.0);
  const auto sim = simulate_log(phi, odd, Velocity::Zero(), 1e-3, 0.137);
  double worst = 0.0;
  for (std::size_t k = 0; k < odd.size(); ++k)
    worst = std::max({worst, std::abs(sim[k](0) - odd.u[k]), std::abs(sim[k](1) - odd.w[k])});
  EXPECT_LT(worst, 1e-10);
}

TEST(Delay, EstimatedWithPhiWithinAFractionOfASample) {
  const Phi truth = phi_sets::pioneer3dx();
  IdentificationSettings o;
  o.estimate_delay = true;
  for (double d : {0.12, 0.05}) {
    const IdentificationReport r = identify({delayed_log(truth, 0.01, 11, d)}, {}, o);
    ASSERT_TRUE(r.delay_s.has_value());
    EXPECT_TRUE(r.delay_estimated);
    // One sample is 20 ms; with 0.01 noise the estimate's std error is ~0.2 ms.
    EXPECT_NEAR(*r.delay_s, d, 0.002) << d;
    ASSERT_TRUE(r.delay_ci95.has_value());
    EXPECT_LE(r.delay_ci95->first, *r.delay_s);
    EXPECT_GE(r.delay_ci95->second, *r.delay_s);
    for (int i : {0, 1, 3, 5})
      EXPECT_NEAR(r.phi[i], truth[i], 0.01 * std::abs(truth[i])) << d << " phi" << i + 1;
    EXPECT_FALSE(r.delay_at_bound) << d;
  }
}

// A dead time longer than the search covers (2.5 s against the bound of
// max_delay_s = 1 s) pins the estimate to the bound: flagged, never passed
// off as an estimate with a narrow interval.
TEST(Delay, ADeadTimeBeyondTheSearchIsFlaggedAtTheBound) {
  IdentificationSettings o;
  o.estimate_delay = true;
  const IdentificationReport r =
      identify({delayed_log(phi_sets::pioneer3dx(), 0.01, 11, 2.5)}, {}, o);
  ASSERT_TRUE(r.delay_s.has_value());
  EXPECT_GE(*r.delay_s, o.max_delay_s * (1.0 - kDelayBoundTolerance));
  EXPECT_TRUE(r.delay_at_bound);
}

TEST(Delay, ZeroDelayIsNotMistakenForAPositiveOne) {
  IdentificationSettings o;
  o.estimate_delay = true;
  for (std::uint64_t seed : {21u, 22u}) {
    const IdentificationReport r =
        identify({delayed_log(phi_sets::paper(), 0.01, seed, 0.0)}, {}, o);
    ASSERT_TRUE(r.delay_s.has_value());
    EXPECT_GE(*r.delay_s, 0.0);
    EXPECT_LT(*r.delay_s, 0.002) << seed;  // a tenth of a sample
  }
}

TEST(Delay, AGivenDelayIsHeldAndWithoutOneTheFitIsUnchanged) {
  const IdentificationLog log = delayed_log(phi_sets::paper(), 0.01, 5, 0.1, 60.0);
  IdentificationSettings held;
  held.delay_s = 0.1;
  const IdentificationReport r = identify({log}, {}, held);
  EXPECT_EQ(*r.delay_s, 0.1);
  EXPECT_FALSE(r.delay_estimated);
  for (int i : {0, 1, 3, 5})
    EXPECT_NEAR(r.phi[i], phi_sets::paper()[i], 0.01 * phi_sets::paper()[i]);
  // No delay option: no dead time in the model nor in the report.
  const IdentificationReport plain = identify({log}, {}, IdentificationSettings{});
  EXPECT_FALSE(plain.delay_s.has_value());
  IdentificationSettings bad;
  bad.estimate_delay = true;
  bad.method = Method::kEquationError;
  EXPECT_THROW(identify({log}, {}, bad), InputError);
  bad = IdentificationSettings{};
  bad.delay_s = -0.1;
  EXPECT_THROW(identify({log}, {}, bad), InputError);
}

}  // namespace
}  // namespace formtune::identification
