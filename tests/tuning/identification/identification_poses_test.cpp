// Logs from poses: model-made poses give back the model's velocities to the
// smoothing error, a wrapped heading the same log, gaps separate segments, and
// phi after identification.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "formtune/models/errors.hpp"
#include "formtune/tuning/identification/excitation.hpp"
#include "formtune/tuning/identification/identification.hpp"
#include "formtune/tuning/identification/pose_log.hpp"
#include "formtune/formats/pose_log_file.hpp"

namespace formtune::identification {
namespace {

struct ModelRun {
  IdentificationLog velocities;  // the true (noise-free) velocities and the commands
  PoseLog poses;
};

ModelRun model_run(const Phi& phi, double pose_noise_xy, double pose_noise_psi, std::uint64_t seed,
                   double delay_s = 0.0) {
  ExcitationSettings o;
  o.seed = seed;
  o.delay_s = delay_s;
  o.pose_noise_xy = pose_noise_xy;
  o.pose_noise_psi = pose_noise_psi;
  ModelRun r;
  r.velocities = excite(phi, make_commands(o), o, &r.poses);
  return r;
}

CommandLog commands_of(const IdentificationLog& log) {
  return {log.source, log.t, log.u_ref, log.w_ref};
}

TEST(FromPoses, NoiseFreePosesGiveTheVelocitiesToTheSmoothingError) {
  const ModelRun run = model_run(phi_sets::pioneer3dx(), 0.0, 0.0, 3);
  const FromPosesResult r = log_from_poses(run.poses, commands_of(run.velocities));
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_EQ(r.rate_hz, 50.0);
  EXPECT_EQ(r.half_window_s, 0.1);
  const IdentificationLog& log = r.segments[0];
  // The grid is the poses' own times from 0.1 s to 119.9 s.
  ASSERT_EQ(log.size(), 5991u);
  double su = 0.0, sw = 0.0, mu = 0.0, mw = 0.0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    const std::size_t i = k + 5;
    ASSERT_NEAR(log.t[k], run.velocities.t[i], 1e-9);
    EXPECT_EQ(log.u_ref[k], run.velocities.u_ref[i]);
    EXPECT_EQ(log.w_ref[k], run.velocities.w_ref[i]);
    const double eu = log.u[k] - run.velocities.u[i], ew = log.w[k] - run.velocities.w[i];
    su += eu * eu;
    sw += ew * ew;
    mu = std::max(mu, std::abs(eu));
    mw = std::max(mw, std::abs(ew));
  }
  su = std::sqrt(su / log.size());
  sw = std::sqrt(sw / log.size());
  // The degree-4 fit over +-0.1 s is exact for quartics; its error comes from
  // the kinks of u, w at the command jumps (docs/identification.md: measured
  // rms 0.6 mm/s and 4 mrad/s, at most 6 mm/s and 40 mrad/s next to a jump).
  EXPECT_LT(su, 1.5e-3);
  EXPECT_LT(sw, 8e-3);
  EXPECT_LT(mu, 1.2e-2);
  EXPECT_LT(mw, 8e-2);
  // The axle midpoint has no lateral velocity: what is left is smoothing error,
  // a hundredth of that of u.
  EXPECT_LT(r.lateral_rms, 1e-4);
  std::printf("smoothing error: u rms %.3g max %.3g m/s, w rms %.3g max %.3g rad/s\n", su, mu, sw,
              mw);
}

TEST(FromPoses, UnixTimestampsGiveTheSameLogAsRelativeTimes) {
  // The same run stamped from t0 = 1e9 s (Unix time): the same rows and the
  // same command at each (a tolerance relative to |t| moved them a second
  // early). The velocities differ by a part of the smoothing error: the
  // +-0.1 s window's edges fall on poses, and with the stamps rounded to
  // ulp(1e9 s) = 1.2e-7 s an edge pose is in or out (measured: rms 6.1e-5 m/s
  // and 6.1e-4 rad/s, a tenth of the smoothing error's 6e-4 and 4e-3 of
  // NoiseFreePosesGiveTheVelocitiesToTheSmoothingError; bounded at half of it).
  const ModelRun run = model_run(phi_sets::pioneer3dx(), 0.0, 0.0, 3);
  const FromPosesResult relative = log_from_poses(run.poses, commands_of(run.velocities));
  constexpr double t0 = 1e9;
  PoseLog poses = run.poses;
  for (double& t : poses.t) t += t0;
  CommandLog commands = commands_of(run.velocities);
  for (double& t : commands.t) t += t0;
  FromPosesSettings o;
  o.rate_hz = relative.rate_hz;
  const FromPosesResult absolute = log_from_poses(poses, commands, o);
  ASSERT_EQ(absolute.segments.size(), 1u);
  const IdentificationLog &a = absolute.segments[0], &r = relative.segments[0];
  ASSERT_EQ(a.size(), r.size());
  std::size_t command_changes = 0;
  double du = 0.0, dw = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_NEAR(a.t[k] - t0, r.t[k], 1e-6) << k;
    ASSERT_EQ(a.u_ref[k], r.u_ref[k]) << "row " << k << " at t0 + " << r.t[k];
    ASSERT_EQ(a.w_ref[k], r.w_ref[k]) << "row " << k;
    du += (a.u[k] - r.u[k]) * (a.u[k] - r.u[k]);
    dw += (a.w[k] - r.w[k]) * (a.w[k] - r.w[k]);
    if (k > 0 && r.u_ref[k] != r.u_ref[k - 1]) ++command_changes;
  }
  EXPECT_GT(command_changes, 50u);  // the commands do change along the log
  std::printf("Unix times against relative: u rms %.3g m/s, w rms %.3g rad/s\n",
              std::sqrt(du / a.size()), std::sqrt(dw / a.size()));
  EXPECT_LT(std::sqrt(du / a.size()), 3e-4);
  EXPECT_LT(std::sqrt(dw / a.size()), 2e-3);
}

TEST(FromPoses, NoDerivativeExtrapolatesAcrossAPoseIntervalLongerThanTheHalfWindow) {
  // The reproducer: noisy poses with those of 60.0 < t < 60.17 s deleted, an
  // interval of 0.18 s, under the 0.2 s gap that would cut the log. Grid
  // samples with no pose within the 0.1 s half window on one side are left
  // out (and listed), and so are those whose window straddles the interval:
  // the rest keep the smoothing error. Before, the
  // one-sided fit gave u = -2.09 m/s where the truth is 0.17.
  ExcitationSettings o;
  o.seed = 7;
  o.noise_u = o.noise_w = 0.01;
  o.pose_noise_xy = 0.001;
  o.pose_noise_psi = 0.002;
  PoseLog poses;
  const IdentificationLog truth = excite(phi_sets::pioneer3dx(), make_commands(o), o, &poses);
  PoseLog cut = poses;
  cut.t.clear();
  cut.x.clear();
  cut.y.clear();
  cut.psi.clear();
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (poses.t[k] > 60.0 + 1e-9 && poses.t[k] < 60.17) continue;
    cut.t.push_back(poses.t[k]);
    cut.x.push_back(poses.x[k]);
    cut.y.push_back(poses.y[k]);
    cut.psi.push_back(poses.psi[k]);
  }
  const FromPosesResult r = log_from_poses(cut, commands_of(truth));
  EXPECT_EQ(r.gaps, 0u);  // 0.18 s < the 0.2 s gap: one segment
  ASSERT_EQ(r.segments.size(), 1u);
  ASSERT_EQ(r.hole_count, 1u);
  ASSERT_EQ(r.holes.size(), 1u);
  // The windows (+-0.1 s) that reach into (60.0, 60.18): grid times in
  // (59.9, 60.28), i.e. 59.92 .. 60.26 every 0.02 s.
  EXPECT_NEAR(r.holes[0].first, 59.92, 1e-9);
  EXPECT_NEAR(r.holes[0].second, 60.26, 1e-9);
  EXPECT_EQ(r.hole_samples, 18u);
  // Every sample left is a smoothed derivative, not an extrapolation: within
  // the noise-free smoothing error's maximum of NoiseFreePoses... plus the
  // pose noise's share, 0.1 m/s, of the noise-free velocity (the log's u
  // column is measured with noise 0.01; the truth below is its noise-free
  // value up to that noise).
  const IdentificationLog& log = r.segments[0];
  double worst = 0.0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    if (std::abs(log.t[k] - 60.09) > 0.5) continue;
    const auto i = static_cast<std::size_t>(std::lround(log.t[k] / 0.02));
    worst = std::max(worst, std::abs(log.u[k] - truth.u[i]));
  }
  EXPECT_LT(worst, 0.1);
}

TEST(FromPoses, WrappedHeadingGivesTheSameLog) {
  const ModelRun run = model_run(phi_sets::paper(), 0.001, 0.002, 4);
  PoseLog wrapped = run.poses;
  for (double& p : wrapped.psi) p = std::remainder(p, 2.0 * std::numbers::pi);
  const FromPosesResult a = log_from_poses(run.poses, commands_of(run.velocities));
  const FromPosesResult b = log_from_poses(wrapped, commands_of(run.velocities));
  ASSERT_EQ(a.segments[0].size(), b.segments[0].size());
  for (std::size_t k = 0; k < a.segments[0].size(); ++k) {
    EXPECT_NEAR(a.segments[0].u[k], b.segments[0].u[k], 1e-9);
    EXPECT_NEAR(a.segments[0].w[k], b.segments[0].w[k], 1e-9);
  }
}

TEST(FromPoses, GapsCutSegmentsThatIdentifyFitsAsExperimentsAndPhiWithinOnePercent) {
  const Phi truth = phi_sets::pioneer3dx();
  const ModelRun run = model_run(truth, 0.001, 0.002, 5, 0.1);
  // Drop the poses of 40 s .. 42 s and thin 70 s .. 80 s to irregular times.
  PoseLog poses;
  for (std::size_t k = 0; k < run.poses.size(); ++k) {
    const double t = run.poses.t[k];
    if (t > 40.0 && t < 42.0) continue;
    if (t > 70.0 && t < 80.0 && k % 3 == 1) continue;
    poses.t.push_back(t);
    poses.x.push_back(run.poses.x[k]);
    poses.y.push_back(run.poses.y[k]);
    poses.psi.push_back(run.poses.psi[k]);
  }
  poses.source = "poses.csv";
  const FromPosesResult r = log_from_poses(poses, commands_of(run.velocities));
  ASSERT_EQ(r.segments.size(), 2u);
  EXPECT_EQ(r.gaps, 1u);
  EXPECT_LT(r.segments[0].t.back(), 40.0);
  EXPECT_GT(r.segments[1].t.front(), 42.0);
  // The file round trip keeps the segments apart.
  std::stringstream file;
  write_segmented_log(file, r.segments, {"test"});
  EXPECT_NE(file.str().find("t,u_ref,w_ref,u,w,segment"), std::string::npos);
  IdentificationSettings o;
  o.estimate_delay = true;
  const IdentificationReport id = identify(r.segments, {}, o);
  for (int i : {0, 1, 3, 5})
    EXPECT_NEAR(id.phi[i], truth[i], 0.01 * std::abs(truth[i])) << "phi" << i + 1;
  EXPECT_NEAR(*id.delay_s, 0.1, 0.005);
}

TEST(FromPoses, RefusesBadOptionsAndPosesOutsideTheCommands) {
  const ModelRun run = model_run(phi_sets::paper(), 0.0, 0.0, 6);
  FromPosesSettings bad;
  bad.degree = 0;
  EXPECT_THROW(log_from_poses(run.poses, commands_of(run.velocities), bad), InputError);
  CommandLog late = commands_of(run.velocities);
  for (double& t : late.t) t += 1000.0;
  EXPECT_THROW(log_from_poses(run.poses, late), InputError);
}

// Input that makes numbers no log can hold is refused, never written: a
// pose of 1e308 (its differences overflow), times near 2^60 (the grid index
// would overflow) — and a pose of 1e150, whose velocities are finite but
// whose squares are not, still gets finite statistics.
TEST(FromPoses, HugePosesAndTimesAreRefusedOrSummarizedFinitely) {
  const ModelRun run = model_run(phi_sets::paper(), 0.0, 0.0, 6);
  const CommandLog commands = commands_of(run.velocities);
  PoseLog huge = run.poses;
  huge.x[huge.size() / 2] = 1e308;
  huge.x[huge.size() / 2 + 1] = -1e308;
  EXPECT_THAT([&] { log_from_poses(huge, commands); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("are not finite")));
  PoseLog large = run.poses;
  large.x[large.size() / 2] = 1e150;
  const FromPosesResult r = log_from_poses(large, commands);
  EXPECT_TRUE(std::isfinite(r.u_rms) && std::isfinite(r.lateral_rms)) << r.u_rms;
  EXPECT_GT(r.u_rms, 1e100);
  PoseLog late = run.poses;
  CommandLog late_commands = commands;
  for (double& t : late.t) t += std::ldexp(1.0, 60);
  for (double& t : late_commands.t) t += std::ldexp(1.0, 60);
  FromPosesSettings fast;
  fast.rate_hz = 100.0;
  EXPECT_THAT([&] { log_from_poses(late, late_commands, fast); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("below 2^53")));
}

}  // namespace
}  // namespace formtune::identification
