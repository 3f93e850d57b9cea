// Model adequacy and honest intervals: the whiteness test's rejection rate on
// white noise and on correct models with white noise, its power against
// coloured noise and a wrong model, and the coverage of the Newey-West
// intervals on coloured noise where the white-noise ones undercover.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <utility>
#include <vector>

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

TEST(Adequacy, WhiteNoiseIsRejectedAtItsLevel) {
  // 200 pure Gaussian sequences (n = 2000) against slowly varying commands:
  // each log-level verdict rejects with probability <= alpha = 0.01 (the
  // whiteness verdict by Holm over the 40 lags, the cross-correlation one by
  // Bonferroni over the 4 pairs: 1 - 0.9975^4 = 0.00996). Binomial(200, 0.01):
  // P(X >= 7) = 0.0045, so at most 6 rejections each.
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

/// n samples of white noise and of a held random command (a level every 25
/// samples, like a PRBS) from g.
struct Residuals {
  std::vector<double> ru, rw, ur, wr;
};
Residuals white_residuals(std::mt19937_64& g, std::size_t n) {
  std::normal_distribution<double> n01;
  Residuals r{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n),
              std::vector<double>(n)};
  double level_u = 0.0, level_w = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    r.ru[k] = n01(g);
    r.rw[k] = n01(g);
    if (k % 25 == 0) {
      level_u = n01(g);
      level_w = n01(g);
    }
    r.ur[k] = level_u;
    r.wr[k] = level_w;
  }
  return r;
}

TEST(Adequacy, HolmHoldsTheWhitenessFalseAlarmRateAtAlphaOverAllLagsAndChannels) {
  // 400 seeds of truly white residuals (n = 2000, 20 lags of u and w: a family
  // of 40 lag tests). Each seed is one Bernoulli trial of "called not white"
  // with probability at most alpha = 0.01, so the count is at most
  // Binomial(400, 0.01) (mean 4): P(X >= 12) = 0.00085, and a correct test
  // fails this bound of 11 less than once in a thousand sets of seeds (these
  // seeds are fixed: measured 3). The same lag tests at alpha each, without the
  // correction, call 1 - 0.99^40 = 33% of them not white (mean 132), far above
  // the bound: the count is checked against that too, so the bound can fail.
  const double alpha = 0.01;
  std::mt19937_64 g(27);
  int not_white = 0, uncorrected = 0;
  for (int seed = 0; seed < 400; ++seed) {
    const Residuals r = white_residuals(g, 2000);
    const Adequacy a = detail::adequacy(r.ru, r.rw, r.ur, r.wr, 20, alpha);
    ASSERT_EQ(a.hypotheses, 40);
    ASSERT_EQ(a.u.lag_p_values.size(), 20u);
    not_white += !a.white;
    EXPECT_EQ(a.white, a.p_value > alpha) << seed;  // the adjusted p-value says the verdict
    bool any = false;
    for (const Whiteness* c : {&a.u, &a.w})
      for (double p : c->lag_p_values) any = any || p <= alpha;
    uncorrected += any;
  }
  std::printf("white residuals called not white: %d of 400 (uncorrected lag tests: %d)\n",
              not_white, uncorrected);
  EXPECT_LE(not_white, 11);
  EXPECT_GT(uncorrected, 80);
}

TEST(Adequacy, HolmRejectsStepDownAndFlagsCorrelatedResiduals) {
  // AR(1) residuals in u (coefficient 0.5: r_k = 0.5^k), white ones in w: the
  // lags near 1 of u are rejected, none of w, in every trial; the rejected set
  // is Holm's: the i-th smallest p-value (from 0) is rejected while
  // p <= alpha / (40 - i).
  std::mt19937_64 g(3);
  std::normal_distribution<double> n01;
  for (int trial = 0; trial < 20; ++trial) {
    Residuals r = white_residuals(g, 2000);
    for (std::size_t k = 1; k < r.ru.size(); ++k) r.ru[k] = 0.5 * r.ru[k - 1] + n01(g);
    const Adequacy a = detail::adequacy(r.ru, r.rw, r.ur, r.wr, 20, 0.01);
    EXPECT_FALSE(a.white);
    EXPECT_FALSE(a.u.white);
    ASSERT_FALSE(a.u.rejected_lags.empty());
    EXPECT_EQ(a.u.rejected_lags.front(), 1);
    EXPECT_EQ(a.p_value_channel, "u");
    EXPECT_EQ(a.p_value_lag, 1);
    EXPECT_LT(a.p_value, 1e-10);
    std::vector<std::pair<double, int>> p;  // (p-value, lag; w's lags as 100 + k)
    for (int k = 0; k < 20; ++k) {
      p.emplace_back(a.u.lag_p_values[k], k + 1);
      p.emplace_back(a.w.lag_p_values[k], 101 + k);
    }
    std::sort(p.begin(), p.end());
    std::vector<int> holm_u, holm_w;
    for (std::size_t i = 0; i < p.size() && p[i].first <= 0.01 / (40.0 - i); ++i)
      (p[i].second > 100 ? holm_w : holm_u).push_back(p[i].second % 100);
    std::sort(holm_u.begin(), holm_u.end());
    std::sort(holm_w.begin(), holm_w.end());
    EXPECT_EQ(a.u.rejected_lags, holm_u);
    EXPECT_EQ(a.w.rejected_lags, holm_w);
    EXPECT_EQ(a.w.white, holm_w.empty());
    // A step down: lag 2 (r = 0.25, z ~ 11) is rejected after lag 1, at the
    // level alpha / 39.
    ASSERT_GE(a.u.rejected_lags.size(), 2u);
    EXPECT_EQ(a.u.rejected_lags[1], 2);
  }
  // One correlated lag alone (e_i = x_i + 0.25 x_{i-5}: r_5 = 0.24, the others 0).
  for (int trial = 0; trial < 5; ++trial) {
    Residuals r = white_residuals(g, 2000);
    std::vector<double> x = r.rw;
    for (std::size_t k = 5; k < x.size(); ++k) r.rw[k] = x[k] + 0.25 * x[k - 5];
    const Adequacy a = detail::adequacy(r.ru, r.rw, r.ur, r.wr, 20, 0.01);
    EXPECT_FALSE(a.white);
    EXPECT_EQ(a.w.rejected_lags, std::vector<int>{5});
    EXPECT_EQ(a.p_value_channel, "w");
    EXPECT_EQ(a.p_value_lag, 5);
  }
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
