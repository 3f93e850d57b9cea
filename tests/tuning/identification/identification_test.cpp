// Identification of phi: the integrator, the differentiator, exact and
// noisy recovery, interval coverage, robust loss, unidentifiable parameters.
#include "formtune/tuning/identification/identification.hpp"

#include <ceres/jet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "formtune/formats/identification_log.hpp"
#include "formtune/models/errors.hpp"
#include "fixtures/test_logs.hpp"
#include "formtune/tuning/identification/excitation.hpp"
#include "formtune/tuning/identification/log_integrator.hpp"
#include "formtune/tuning/identification/savitzky_golay.hpp"

namespace formtune::identification {
namespace {

using testing::make_log;

const std::vector<std::pair<std::string, Phi>>& all_sets() {
  static const std::vector<std::pair<std::string, Phi>> sets = {
      {"paper", phi_sets::paper()},
      {"pioneer3dx_laser", phi_sets::pioneer3dx_laser()},
      {"pioneer3dx", phi_sets::pioneer3dx()},
      {"pioneer2_pc", phi_sets::pioneer2_pc()}};
  return sets;
}

double rel(double estimate, double truth) { return std::abs(estimate / truth - 1.0); }

// ---------------------------------------------------------------------------
TEST(SavitzkyGolay, ExactOnAQuadraticOnAnIrregularGridWithAGap) {
  std::vector<double> t, y;
  double s = 0.0;
  for (int k = 0; k < 200; ++k) {
    s += 0.005 + 0.01 * ((k * 7) % 5) / 4.0 + (k == 100 ? 1.0 : 0.0);  // uneven, one 1 s gap
    t.push_back(s);
    y.push_back(0.3 - 1.5 * s + 0.7 * s * s);
  }
  const SmoothedSignal f = savitzky_golay(t, y, {2, 0.05});
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_NEAR(f.value[k], y[k], 1e-9);
    EXPECT_NEAR(f.derivative[k], -1.5 + 1.4 * t[k], 1e-8);
  }
}

TEST(SavitzkyGolay, RefusesBadOptions) {
  EXPECT_THROW(savitzky_golay({0, 1, 2}, {0, 1, 2}, {0, 0.1}), std::invalid_argument);
  EXPECT_THROW(savitzky_golay({0, 1, 2}, {0, 1}, {2, 0.1}), std::invalid_argument);
  EXPECT_THROW(
      savitzky_golay({0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, {8, 10.0}),
      std::invalid_argument);  // degree above 7
}

// ---------------------------------------------------------------------------
TEST(LogIntegrator, MatchesTheExactLagWithoutCoupling) {
  // phi3 = phi5 = 0: each channel is a first-order lag with a known solution.
  Phi phi;
  phi << 0.4, 0.3, 0.0, 0.9, 0.0, 1.1;
  const Velocity x0(0.1, -0.2);
  const double ur = 0.5, wr = 0.7, dt = 0.8;
  const Velocity x = rk4_interval<double, double>(phi, x0, ur, wr, dt, substep_count(dt, 0.01));
  const double u = ur / 0.9 + (0.1 - ur / 0.9) * std::exp(-dt * 0.9 / 0.4);
  const double w = wr / 1.1 + (-0.2 - wr / 1.1) * std::exp(-dt * 1.1 / 0.3);
  // RK4 global error ~ T (h lambda)^4 lambda / 120 with h lambda = 0.037: ~ 1e-8.
  EXPECT_NEAR(x(0), u, 1e-8);
  EXPECT_NEAR(x(1), w, 1e-8);
}

TEST(LogIntegrator, SubstepsCoverTheInterval) {
  EXPECT_EQ(substep_count(0.02, 0.01), 2);
  EXPECT_EQ(substep_count(0.01, 0.01), 1);
  EXPECT_EQ(substep_count(1.0, 0.01), 100);
  EXPECT_EQ(substep_count(1e-6, 0.01), 1);
}

TEST(LogIntegrator, JetDerivativesMatchFiniteDifferences) {
  using J = ceres::Jet<double, 8>;
  const Phi phi0 = phi_sets::pioneer3dx();
  const Velocity x0(0.2, 0.5);
  PhiT<J> phi;
  for (int i = 0; i < 6; ++i) phi[i] = J(phi0[i], i);
  VelocityT<J> x(J(x0(0), 6), J(x0(1), 7));
  const VelocityT<J> y = rk4_interval<J, J>(phi, x, 0.4, -0.6, 0.3, 30);
  for (int p = 0; p < 8; ++p) {
    // Central differences, step 1e-6: truncation O(h^2) ~ 1e-12, rounding ~ 1e-10.
    const double h = 1e-6;
    Phi pp = phi0, pm = phi0;
    Velocity xp = x0, xm = x0;
    if (p < 6) {
      pp[p] += h;
      pm[p] -= h;
    } else {
      xp(p - 6) += h;
      xm(p - 6) -= h;
    }
    const Velocity fd = (rk4_interval<double, double>(pp, xp, 0.4, -0.6, 0.3, 30) -
                         rk4_interval<double, double>(pm, xm, 0.4, -0.6, 0.3, 30)) /
                        (2 * h);
    EXPECT_NEAR(y(0).v[p], fd(0), 1e-7) << "parameter " << p;
    EXPECT_NEAR(y(1).v[p], fd(1), 1e-7) << "parameter " << p;
  }
}

// ---------------------------------------------------------------------------
TEST(Excite, SameSeedSameLogAndTheNoiseHasItsStd) {
  const IdentificationLog a = make_log(phi_sets::paper(), 0.01, 7, Signal::kPrbs, 60.0);
  const IdentificationLog b = make_log(phi_sets::paper(), 0.01, 7, Signal::kPrbs, 60.0);
  const IdentificationLog c = make_log(phi_sets::paper(), 0.01, 8, Signal::kPrbs, 60.0);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.w_ref, b.w_ref);
  EXPECT_NE(a.u, c.u);
  EXPECT_EQ(a.size(), 3001u);
  const IdentificationLog clean = make_log(phi_sets::paper(), 0.0, 7, Signal::kPrbs, 60.0);
  double sq = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) sq += (a.w[k] - clean.w[k]) * (a.w[k] - clean.w[k]);
  EXPECT_NEAR(std::sqrt(sq / a.size()), 0.01, 0.0005);
}

TEST(Excite, EverySignalExcitesBothChannels) {
  for (Signal s : {Signal::kSteps, Signal::kPrbs, Signal::kChirp}) {
    const IdentificationLog log = make_log(phi_sets::paper(), 0.0, 1, s, 60.0);
    const auto [ulo, uhi] = std::minmax_element(log.u_ref.begin(), log.u_ref.end());
    const auto [wlo, whi] = std::minmax_element(log.w_ref.begin(), log.w_ref.end());
    EXPECT_GT(*uhi - *ulo, 0.3) << signal_name(s);
    EXPECT_GT(*whi - *wlo, 1.0) << signal_name(s);
  }
}

TEST(Excite, RefusesBadOptions) {
  ExcitationSettings o;
  o.rate_hz = 0.0;
  EXPECT_EQ(o.validate(), "excitation option rate = 0: must be > 0");
  EXPECT_THAT([&] { make_commands(o); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("rate")));
  EXPECT_EQ(ExcitationSettings{}.validate(), "");
  ExcitationSettings p;
  Phi bad = phi_sets::paper();
  bad[0] = -1.0;
  EXPECT_THROW(excite(bad, make_commands(p), p), InputError);
}

// ---------------------------------------------------------------------------
TEST(Identify, RecoversPhiExactlyFromNoiseFreeLogs) {
  for (const auto& [name, phi] : all_sets()) {
    const IdentificationLog log = make_log(phi, 0.0, 11, Signal::kPrbs, 60.0);
    const IdentificationReport r = identify({log}, {}, {});
    EXPECT_TRUE(r.unidentifiable.empty()) << name;
    for (int i = 0; i < 6; ++i)
      EXPECT_NEAR(r.phi[i], phi[i], 1e-6 * std::max(1.0, std::abs(phi[i])))
          << name << " " << kPhiNames[i];
    ASSERT_TRUE(r.fit.u.nrmse_pct.has_value());
    EXPECT_LT(*r.fit.u.nrmse_pct, 1e-3);
  }
}

TEST(Identify, EquationErrorIsAGoodFirstEstimateOnNoiseFreeLogs) {
  IdentificationSettings o;
  o.method = Method::kEquationError;
  for (const auto& [name, phi] : all_sets()) {
    const IdentificationReport r = identify({make_log(phi, 0.0, 12, Signal::kPrbs, 60.0)}, {}, o);
    for (int i : {0, 1, 3, 5})
      EXPECT_LT(rel(r.phi[i], phi[i]), 0.03) << name << " " << kPhiNames[i];
  }
}

// The judged case: ~2 min at 50 Hz, noise 0.01 m/s and 0.01 rad/s.
TEST(Identify, RecoversPhiFromNoisyLogsAndTheIntervalsCoverTheTruth) {
  int covered = 0, intervals = 0;
  std::uint64_t seed = 100;
  for (const auto& [name, phi] : all_sets())
    for (int run = 0; run < 3; ++run) {
      const IdentificationReport r = identify({make_log(phi, 0.01, ++seed)}, {}, {});
      EXPECT_TRUE(r.unidentifiable.empty()) << name << " seed " << seed;
      for (int i : {0, 1, 3, 5})
        EXPECT_LT(rel(r.phi[i], phi[i]), 0.03) << name << " seed " << seed << " " << kPhiNames[i];
      for (int i = 0; i < 6; ++i) {
        ASSERT_TRUE(r.std_error[i] && r.ci95[i]);
        EXPECT_TRUE(std::isfinite(*r.std_error[i]));
        ++intervals;
        if (r.ci95[i]->first <= phi[i] && phi[i] <= r.ci95[i]->second) ++covered;
      }
      EXPECT_NEAR(r.residual_variance, 1.0, 0.1);
      EXPECT_NEAR(r.noise_u, 0.01, 0.001);
    }
  // 72 nominal-95% intervals: expect ~68; 61 is 3.9 standard deviations below.
  EXPECT_GE(covered, 61) << covered << " of " << intervals;
}

TEST(Identify, HandlesTheIrregularMrclamCommands) {
  CommandLog commands =
      read_command_log(std::string(FORMTUNE_DATA_DIR) + "/mrclam-robot1-commands.csv");
  ExcitationSettings o;
  o.signal = Signal::kReplay;
  o.duration_s = 300.0;
  o.noise_u = o.noise_w = 0.01;
  o.seed = 5;
  const Phi phi = phi_sets::paper();
  const IdentificationLog log = excite(phi, commands, o);
  const IdentificationReport r = identify({log}, {}, {});
  for (int i : {0, 1, 3, 5}) {
    ASSERT_TRUE(r.std_error[i]) << kPhiNames[i];
    EXPECT_LT(rel(r.phi[i], phi[i]), 0.05) << kPhiNames[i];
  }
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(std::isfinite(r.phi[i]));
    if (r.ci95[i]) {
      EXPECT_TRUE(std::isfinite(r.ci95[i]->first) && std::isfinite(r.ci95[i]->second));
    }
  }
}

TEST(Identify, RobustLossRejectsOutliersThatSpoilLeastSquares) {
  const Phi phi = phi_sets::paper();
  IdentificationLog log = make_log(phi, 0.01, 21);
  // Every 25th sample (4%) gets a one-sided spike, as a dropped or stale reading would.
  for (std::size_t k = 3; k < log.size(); k += 25) {
    log.u[k] += 0.4;
    log.w[k] -= 0.8;
  }
  const IdentificationReport plain = identify({log}, {}, {});
  double worst_plain = 0.0;
  for (int i : {0, 1, 3, 5}) worst_plain = std::max(worst_plain, rel(plain.phi[i], phi[i]));
  EXPECT_GT(worst_plain, 0.03);
  for (Loss loss : {Loss::kHuber, Loss::kCauchy}) {
    IdentificationSettings o;
    o.loss = loss;
    const IdentificationReport r = identify({log}, {}, o);
    for (int i : {0, 1, 3, 5})
      EXPECT_LT(rel(r.phi[i], phi[i]), 0.03) << loss_name(loss) << " " << kPhiNames[i];
    EXPECT_GT(r.fit.u.outliers, 100u);
  }
}

TEST(Identify, NoTurningLeavesPhi3AndPhi5Unidentifiable) {
  const Phi phi = phi_sets::paper();
  // A constant command with w_ref = 0 from rest: only the u channel is excited.
  ExcitationSettings o;
  o.signal = Signal::kSteps;
  o.hold_s = 1000.0;
  o.noise_u = o.noise_w = 0.01;
  IdentificationLog log = excite(phi, make_commands(o), o);
  ASSERT_EQ(log.w_ref.front(), 0.0);
  const IdentificationReport r = identify({log}, {}, {});
  EXPECT_THAT(r.unidentifiable, ::testing::IsSupersetOf({"phi3", "phi5"}));
  EXPECT_THAT(r.unidentifiable, ::testing::Not(::testing::Contains("phi4")));
  EXPECT_LT(rel(r.phi[3], phi[3]), 0.03);
  EXPECT_FALSE(r.std_error[2].has_value());
  EXPECT_FALSE(r.correlation[2][3].has_value());
  for (const auto& [name, why] : r.reasons)
    if (name == "phi3" || name == "phi5") {
      EXPECT_THAT(why, ::testing::HasSubstr("turning")) << name;
    }
  for (int i = 0; i < 6; ++i) {
    EXPECT_TRUE(std::isfinite(r.phi[i]));
    if (r.std_error[i]) {
      EXPECT_TRUE(std::isfinite(*r.std_error[i]));
    }
  }
}

TEST(Identify, SeveralExperimentsFixedParametersAndValidation) {
  Phi phi = phi_sets::pioneer3dx();
  phi[2] = 0.0;
  IdentificationSettings o;
  o.fixed[2] = 0.0;
  const IdentificationReport r = identify(
      {make_log(phi, 0.0, 31, Signal::kPrbs, 30.0), make_log(phi, 0.0, 32, Signal::kChirp, 30.0)},
      {make_log(phi, 0.01, 33, Signal::kSteps, 30.0)}, o);
  EXPECT_TRUE(r.fixed[2]);
  EXPECT_EQ(r.phi[2], 0.0);
  EXPECT_EQ(*r.std_error[2], 0.0);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r.phi[i], phi[i], 1e-6);
  EXPECT_EQ(r.fit.files.size(), 2u);
  ASSERT_TRUE(r.validation.has_value());
  EXPECT_NEAR(r.validation->u.rms, 0.01, 0.001);  // the model explains all but the noise
  EXPECT_NEAR(r.validation->w.rms, 0.01, 0.001);
}

TEST(Identify, AStopRequestStillReportsAFiniteEstimate) {
  std::atomic<bool> stop{true};
  IdentifyOptions o;
  o.stop = &stop;
  const IdentificationReport r =
      identify({make_log(phi_sets::paper(), 0.01, 41, Signal::kPrbs, 30.0)}, {}, {}, o);
  EXPECT_EQ(r.status, IdentificationStatus::kInterrupted);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.phi.allFinite());
}

TEST(Identify, ReportsProgress) {
  int calls = 0;
  IdentifyOptions o;
  o.progress = [&](const Progress& p) {
    ++calls;
    EXPECT_FALSE(p.stage.empty());
  };
  identify({make_log(phi_sets::paper(), 0.01, 42, Signal::kPrbs, 20.0)}, {}, {}, o);
  EXPECT_GT(calls, 2);
}

TEST(Identify, RefusesBadOptions) {
  IdentificationSettings o;
  EXPECT_EQ(o.validate(), "");  // the defaults are consistent
  o.fixed[0] = -0.1;
  // The check returns the reason; identify() throws it unchanged.
  EXPECT_EQ(o.validate(), "identification option fix phi1 = -0.1: must be > 0");
  EXPECT_THAT([&] { identify({make_log(phi_sets::paper(), 0.0, 1, Signal::kPrbs, 5.0)}, {}, o); },
              ::testing::ThrowsMessage<InputError>(::testing::StrEq(o.validate())));
  EXPECT_THAT([&] { identify({}, {}, {}); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("no log")));
}

// A log of n samples at the given times, constant commands and velocities.
IdentificationLog constant_log(const std::string& source, const std::vector<double>& t,
                               double velocity) {
  IdentificationLog log;
  log.source = source;
  log.t = t;
  log.u_ref.assign(t.size(), 0.1);
  log.w_ref.assign(t.size(), 0.2);
  log.u.assign(t.size(), velocity);
  log.w.assign(t.size(), velocity);
  return log;
}

TEST(Identify, RefusesALogThatNeedsTooManyIntegrationSubsteps) {
  // 2e6 s at substeps of at most 10 ms: 2e8 substeps per simulation of the log.
  std::vector<double> t;
  for (int k = 0; k < 11; ++k) t.push_back(k * 1e5);
  t.push_back(2e6);
  const IdentificationLog gap = constant_log("gap.csv", t, 0.05);
  const std::string message =
      "gap.csv: its 2e+06 s need 2e+08 integration substeps of at most 0.01 s, more than the "
      "limit of 1e+07 per log (a gap or a time unit other than seconds?)";
  EXPECT_THAT([&] { identify({gap}, {}, {}); },
              ::testing::ThrowsMessage<InputError>(::testing::StrEq(message)));
  // A validation log is held to the same limit, before any fit.
  EXPECT_THAT(
      [&] { identify({make_log(phi_sets::paper(), 0.0, 1, Signal::kPrbs, 5.0)}, {gap}, {}); },
      ::testing::ThrowsMessage<InputError>(::testing::StrEq(message)));
}

TEST(Identify, RefusesAnEstimateThatCannotBeSimulated) {
  // Velocities of 1e200 in a validation log: the estimate's simulation of it
  // (and its residuals' squares) are not finite, so there is nothing to report.
  std::vector<double> t;
  for (int k = 0; k < 20; ++k) t.push_back(0.02 * k);
  const IdentificationLog huge = constant_log("huge.csv", t, 1e200);
  const IdentificationLog fit = make_log(phi_sets::paper(), 0.01, 43, Signal::kPrbs, 10.0);
  const auto message = ::testing::MatchesRegex(
      "the estimate phi = \\[[-0-9.e+, ]+\\] cannot be simulated on huge\\.csv: its simulated "
      "velocities are not finite \\(check the log's sampling and units\\)");
  EXPECT_THAT([&] { identify({fit}, {huge}, {}); }, ::testing::ThrowsMessage<RunFailure>(message));
  try {
    identify({fit}, {huge}, {});
    ADD_FAILURE() << "no exception";
  } catch (const UnsimulableEstimate& e) {
    EXPECT_FALSE(e.interrupted());
  }
  // A stopped fit's best estimate is held to the same rule, and says it was stopped.
  std::atomic<bool> stop{true};
  IdentifyOptions o;
  o.stop = &stop;
  try {
    identify({fit}, {huge}, {}, o);
    ADD_FAILURE() << "no exception";
  } catch (const UnsimulableEstimate& e) {
    EXPECT_TRUE(e.interrupted());
    EXPECT_THAT(e.what(), message);
  }
}

}  // namespace
}  // namespace formtune::identification
