// Model adequacy and honest intervals: the whiteness test's rejection rate on
// white noise and on correct models with white noise, its power against
// coloured noise and a wrong model, and the coverage of the Newey-West
// intervals on coloured noise where the white-noise ones undercover.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "formtune/tuning/identification/adequacy.hpp"
#include "formtune/tuning/identification/excitation.hpp"
#include "formtune/tuning/identification/identification.hpp"

namespace formtune::identification {
namespace {

IdentificationLog model_log(const Phi& phi, std::uint64_t seed, double duration_s, double ar1) {
  ExcitationSettings o;
  o.duration_s = duration_s;
  o.noise_u = o.noise_w = 0.01;
  o.noise_ar1 = ar1;
  o.seed = seed;
  return excite(phi, make_commands(o), o);
}

TEST(Adequacy, LjungBoxRejectsWhiteNoiseAtItsLevel) {
  // 200 pure Gaussian sequences (n = 2000) against slowly varying commands:
  // the log-level verdict rejects with probability <= alpha = 0.01 (Bonferroni
  // over the two channels gives 1 - 0.995^2 = 0.00998). Binomial(200, 0.01):
  // P(X >= 7) = 0.0045, so at most 6 rejections; the cross-correlation test
  // (also at 0.01) likewise.
  std::mt19937_64 g(5);
  std::normal_distribution<double> n01;
  int white_rejected = 0, cross_rejected = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> ru(2000), rw(2000), ur(2000), wr(2000);
    double level_u = 0.0, level_w = 0.0;
    for (std::size_t k = 0; k < ru.size(); ++k) {
      ru[k] = n01(g);
      rw[k] = n01(g);
      if (k % 25 == 0) {  // a held random command, like a PRBS
        level_u = n01(g);
        level_w = n01(g);
      }
      ur[k] = level_u;
      wr[k] = level_w;
    }
    const Adequacy a = detail::adequacy(ru, rw, ur, wr, 20, 0.01);
    white_rejected += !a.white;
    cross_rejected += !a.uncorrelated_with_commands;
    ASSERT_EQ(a.u.autocorrelation.size(), 20u);
    ASSERT_EQ(a.cross.size(), 4u);
    ASSERT_EQ(a.cross[0].values.size(), 41u);
  }
  EXPECT_LE(white_rejected, 6);
  EXPECT_LE(cross_rejected, 6);
}

TEST(Adequacy, CorrectModelsWithWhiteNoiseAreWhiteColouredNoiseAndWrongModelsAreNot) {
  // 40 fitted model logs (30 s at 50 Hz, white noise): Binomial(40, 0.01) gives
  // P(X >= 3) = 0.008, so at most 2 are called not white.
  int rejected = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const IdentificationReport r =
        identify({model_log(phi_sets::pioneer3dx(), seed, 30.0, 0.0)}, {}, {});
    rejected += !r.fit.adequacy.white;
    ASSERT_EQ(r.fit.logs.size(), 1u);
    EXPECT_EQ(r.fit.logs[0].adequacy.white, r.fit.adequacy.white);  // one log: the same test
  }
  EXPECT_LE(rejected, 2);
  // AR(1) noise with coefficient 0.9: lag-1 autocorrelation 0.9, far outside
  // the band 1.96/sqrt(1501) = 0.05.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const IdentificationReport r =
        identify({model_log(phi_sets::pioneer3dx(), seed, 30.0, 0.9)}, {}, {});
    EXPECT_FALSE(r.fit.adequacy.white);
    EXPECT_GT(r.fit.adequacy.u.autocorrelation[0], 0.8);
    ASSERT_TRUE(r.honest.has_value());
  }
  // A wrong model (phi1 held at half its value) leaves structure in the residuals.
  IdentificationSettings wrong;
  wrong.fixed[0] = 0.5 * phi_sets::pioneer3dx()[0];
  const IdentificationReport r =
      identify({model_log(phi_sets::pioneer3dx(), 7, 30.0, 0.0)}, {}, wrong);
  EXPECT_FALSE(r.fit.adequacy.white);
  EXPECT_FALSE(r.fit.adequacy.uncorrelated_with_commands);
}

TEST(Adequacy, HonestIntervalsCoverTheTruthOnColouredNoise) {
  // 16 logs of 2 min at 50 Hz with AR(1) noise (coefficient 0.9, correlation
  // time ~0.2 s), phi1, phi2, phi4, phi6: 64 (parameter, log) pairs. The
  // white-noise intervals are too narrow by about sqrt((1 + 0.9)/(1 - 0.9)) =
  // 4.4 and cover far less than 95%; the Newey-West ones should cover about
  // 95%. Pairs of one log are correlated, so the count is not exactly
  // binomial; as a binomial(64, 0.95) bound (mean 60.8, sd 1.74), >= 54 is 3.9
  // sd below nominal (a Bartlett HAC undercovers a little in finite samples,
  // which this allows), and the white-noise count must stay under 45 (70%).
  // Measured: 96 of 100 and 36 of 100 over 25 logs.
  const Phi truth = phi_sets::paper();
  int honest_covered = 0, white_covered = 0, pairs = 0;
  for (std::uint64_t seed = 100; seed < 116; ++seed) {
    const IdentificationReport r = identify({model_log(truth, seed, 120.0, 0.9)}, {}, {});
    ASSERT_TRUE(r.honest.has_value());
    EXPECT_EQ(r.honest->method, "newey-west");
    EXPECT_GT(r.honest->bandwidth, 1);
    for (int i : {0, 1, 3, 5}) {
      ++pairs;
      honest_covered +=
          r.honest->ci95[i]->first <= truth[i] && truth[i] <= r.honest->ci95[i]->second;
      white_covered += r.ci95[i]->first <= truth[i] && truth[i] <= r.ci95[i]->second;
    }
  }
  EXPECT_GE(honest_covered, 54) << honest_covered << " of " << pairs;
  EXPECT_LE(white_covered, 45) << white_covered << " of " << pairs;
  std::printf("coverage on AR(1) 0.9 noise: newey-west %d/%d, white-noise %d/%d\n", honest_covered,
              pairs, white_covered, pairs);
}

TEST(Adequacy, HonestIntervalsAgreeWithTheWhiteOnesOnWhiteNoise) {
  // On white noise the sandwich estimates the same variance: the standard
  // errors agree to the estimator's own noise (bandwidth B over n = 6001: a
  // relative error of roughly sqrt(2 B / (3 n)) ~ 10-20%).
  const IdentificationReport r = identify({model_log(phi_sets::paper(), 3, 120.0, 0.0)}, {}, {});
  ASSERT_TRUE(r.honest.has_value());
  for (int i : {0, 1, 3, 5}) {
    const double ratio = *r.honest->std_error[i] / *r.std_error[i];
    EXPECT_GT(ratio, 0.7) << i;
    EXPECT_LT(ratio, 1.4) << i;
  }
}

}  // namespace
}  // namespace formtune::identification
