#include "formtune/tuning/identification/excitation.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "formtune/models/errors.hpp"
#include "formtune/tuning/identification/log_integrator.hpp"

namespace formtune::identification {

const char* signal_name(Signal s) {
  switch (s) {
    case Signal::kSteps: return "steps";
    case Signal::kPrbs: return "prbs";
    case Signal::kChirp: return "chirp";
    case Signal::kReplay: return "replay";
  }
  return "?";
}

std::string ExcitationSettings::validate() const {
  // The first broken rule, as "excitation option FIELD = VALUE: RULE".
  std::string why;
  auto check = [&why](bool ok, const char* field, double value, const char* rule) {
    if (ok || !why.empty()) return;
    std::ostringstream msg;
    msg << "excitation option " << field << " = " << value << ": " << rule;
    why = msg.str();
  };
  const bool replay = signal == Signal::kReplay;
  check(std::isfinite(duration_s) && (replay ? duration_s >= 0.0 : duration_s > 0.0), "duration",
        duration_s, replay ? "must be >= 0 (0 = the whole file)" : "must be > 0");
  check(std::isfinite(rate_hz) && rate_hz > 0.0, "rate", rate_hz, "must be > 0");
  check(std::isfinite(u_max) && u_max > 0.0, "u_max", u_max, "must be > 0");
  check(std::isfinite(w_max) && w_max > 0.0, "w_max", w_max, "must be > 0");
  check(std::isfinite(hold_s) && hold_s > 0.0, "hold", hold_s, "must be > 0");
  check(std::isfinite(chirp_f0_hz) && chirp_f0_hz > 0.0, "chirp_f0", chirp_f0_hz, "must be > 0");
  check(std::isfinite(chirp_f1_hz) && chirp_f1_hz > 0.0, "chirp_f1", chirp_f1_hz, "must be > 0");
  check(std::isfinite(noise_u) && noise_u >= 0.0, "noise_u", noise_u, "must be >= 0");
  check(std::isfinite(noise_w) && noise_w >= 0.0, "noise_w", noise_w, "must be >= 0");
  check(std::isfinite(max_step_s) && max_step_s > 0.0, "max_step", max_step_s, "must be > 0");
  check(initial.allFinite(), "initial", initial.norm(), "must be finite");
  check(std::isfinite(noise_ar1) && noise_ar1 >= 0.0 && noise_ar1 < 1.0, "noise_ar1", noise_ar1,
        "must be in [0, 1)");
  check(std::isfinite(delay_s) && delay_s >= 0.0, "delay", delay_s, "must be >= 0");
  check(std::isfinite(pose_noise_xy) && pose_noise_xy >= 0.0, "pose_noise_xy", pose_noise_xy,
        "must be >= 0");
  check(std::isfinite(pose_noise_psi) && pose_noise_psi >= 0.0, "pose_noise_psi", pose_noise_psi,
        "must be >= 0");
  if (!replay) {
    check(duration_s * rate_hz <= 1e8, "duration*rate", duration_s * rate_hz,
          "must be at most 1e8 samples");
    // The PRBS clock ticks every hold/2: bounded like the samples.
    check(duration_s / hold_s <= 1e8, "duration/hold", duration_s / hold_s,
          "must be at most 1e8 switching times");
  }
  return why;
}

namespace {

// Uniform [0, 1) and standard normal draws built only on std::mt19937_64, whose
// output the standard fixes: the same seed gives the same file everywhere
// (std::*_distribution are implementation-defined).
double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

double standard_normal(std::mt19937_64& g) {
  double u1 = uniform01(g);
  while (u1 <= 0.0) u1 = uniform01(g);
  const double u2 = uniform01(g);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// The state of the "true" robot: pose of the axle midpoint and velocities.
struct RobotState {
  double x = 0.0, y = 0.0, psi = 0.0;
  Velocity v = Velocity::Zero();
};

// RK4 over one piece of constant command; the velocity part is computed exactly
// as rk4_interval computes it, so asking for poses leaves u, w bit for bit.
RobotState rk4_piece(const Phi& phi, RobotState s, double u_ref, double w_ref, double length_s,
                     int substeps, bool poses) {
  if (!poses) {
    s.v = rk4_interval<double, double>(phi, s.v, u_ref, w_ref, length_s, substeps);
    return s;
  }
  const double h = length_s / double(substeps);
  auto pose_rate = [](const Velocity& v, double psi) {
    return Eigen::Vector3d(v(0) * std::cos(psi), v(0) * std::sin(psi), v(1));
  };
  for (int i = 0; i < substeps; ++i) {
    const Eigen::Vector3d p(s.x, s.y, s.psi);
    const Velocity x = s.v;
    const Velocity k1 = velocity_dynamics<double, double>(phi, x(0), x(1), u_ref, w_ref);
    const Eigen::Vector3d q1 = pose_rate(x, p(2));
    const Velocity x2 = x + (0.5 * h) * k1;
    const Eigen::Vector3d p2 = p + (0.5 * h) * q1;
    const Velocity k2 = velocity_dynamics<double, double>(phi, x2(0), x2(1), u_ref, w_ref);
    const Eigen::Vector3d q2 = pose_rate(x2, p2(2));
    const Velocity x3 = x + (0.5 * h) * k2;
    const Eigen::Vector3d p3 = p + (0.5 * h) * q2;
    const Velocity k3 = velocity_dynamics<double, double>(phi, x3(0), x3(1), u_ref, w_ref);
    const Eigen::Vector3d q3 = pose_rate(x3, p3(2));
    const Velocity x4 = x + h * k3;
    const Eigen::Vector3d p4 = p + h * q3;
    const Velocity k4 = velocity_dynamics<double, double>(phi, x4(0), x4(1), u_ref, w_ref);
    const Eigen::Vector3d q4 = pose_rate(x4, p4(2));
    s.v = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    const Eigen::Vector3d pn = p + (h / 6.0) * (q1 + 2.0 * q2 + 2.0 * q3 + q4);
    s.x = pn(0);
    s.y = pn(1);
    s.psi = pn(2);
  }
  return s;
}

}  // namespace

CommandLog make_commands(const ExcitationSettings& o) {
  if (const std::string why = o.validate(); !why.empty()) throw InputError(why);
  if (o.signal == Signal::kReplay)
    throw InputError("excitation: the replay signal takes its commands from a file");
  CommandLog c;
  c.source = signal_name(o.signal);
  const long n = std::lround(o.duration_s * o.rate_hz);
  const double u_lo = -0.2 * o.u_max, u_hi = o.u_max;
  std::mt19937_64 rng(o.seed);
  static const double kStepsU[] = {0.5, 1.0, 0.25, 0.75, 0.0, -0.2};
  static const double kStepsW[] = {0.0, 0.5, -1.0, 1.0, -0.5, 0.25, -0.25};
  double u_level = 0.5 * (u_lo + u_hi), w_level = 0.0;
  long last_tick = -1;
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / o.rate_hz;
    double ur = 0.0, wr = 0.0;
    switch (o.signal) {
      case Signal::kSteps: {
        const long j = static_cast<long>(std::floor(t / o.hold_s + 1e-9));
        ur = kStepsU[j % 6] * o.u_max;
        wr = kStepsW[j % 7] * o.w_max;
        break;
      }
      case Signal::kPrbs: {
        const long tick = static_cast<long>(std::floor(t / (0.5 * o.hold_s) + 1e-9));
        while (last_tick < tick) {
          ++last_tick;
          // Both draws happen at every clock tick so the sequence depends on the
          // seed alone, not on which channel switched.
          const double su = uniform01(rng), lu = uniform01(rng);
          const double sw = uniform01(rng), lw = uniform01(rng);
          if (last_tick == 0 || su < 0.5) u_level = u_lo + (u_hi - u_lo) * lu;
          if (last_tick == 0 || sw < 0.5) w_level = o.w_max * (2.0 * lw - 1.0);
        }
        ur = u_level;
        wr = w_level;
        break;
      }
      case Signal::kChirp: {
        const double T = o.duration_s;
        const double pu = o.chirp_f0_hz * t + (o.chirp_f1_hz - o.chirp_f0_hz) * t * t / (2.0 * T);
        const double pw = o.chirp_f1_hz * t + (o.chirp_f0_hz - o.chirp_f1_hz) * t * t / (2.0 * T);
        ur = 0.5 * (u_lo + u_hi) + 0.5 * (u_hi - u_lo) * std::sin(2.0 * std::numbers::pi * pu);
        wr = o.w_max * std::sin(2.0 * std::numbers::pi * pw);
        break;
      }
      case Signal::kReplay: break;
    }
    c.t.push_back(t);
    c.u_ref.push_back(ur);
    c.w_ref.push_back(wr);
  }
  return c;
}

IdentificationLog excite(const Phi& phi, CommandLog commands, const ExcitationSettings& o,
                         PoseLog* poses) {
  if (const std::string why = o.validate(); !why.empty()) throw InputError(why);
  if (!phi.allFinite() || !(phi(0) > 0.0) || !(phi(1) > 0.0))
    throw InputError("excitation: phi must be finite with phi1, phi2 > 0");
  if (commands.size() < 2) throw InputError(commands.source + ": need at least two commands");
  // Replay: start at 0, limit to the duration.
  const double t0 = commands.t.front();
  std::size_t n = commands.size();
  if (o.signal == Signal::kReplay) {
    for (double& t : commands.t) t -= t0;
    if (o.duration_s > 0.0) {
      n = 0;
      while (n < commands.size() && commands.t[n] <= o.duration_s + 1e-12) ++n;
      if (n < 2)
        throw InputError(commands.source + ": fewer than two commands within the duration");
    }
  }
  IdentificationLog log;
  log.source = commands.source;
  log.t.assign(commands.t.begin(), commands.t.begin() + n);
  log.u_ref.assign(commands.u_ref.begin(), commands.u_ref.begin() + n);
  log.w_ref.assign(commands.w_ref.begin(), commands.w_ref.begin() + n);
  log.u.resize(n);
  log.w.resize(n);
  std::mt19937_64 noise(o.seed ^ 0x9E3779B97F4A7C15ULL);
  std::mt19937_64 pose_noise(o.seed ^ 0xD1B54A32D192ED03ULL);
  const bool want_poses = poses != nullptr;
  if (want_poses) {
    poses->source = log.source;
    poses->t = log.t;
    poses->x.resize(n);
    poses->y.resize(n);
    poses->psi.resize(n);
  }
  const double rho = o.noise_ar1, innovation = std::sqrt(1.0 - rho * rho);
  double color_u = 0.0, color_w = 0.0;
  RobotState state;
  state.v = o.initial;
  std::size_t j = 0;  // the row whose command acts (delayed by o.delay_s)
  for (std::size_t k = 0; k < n; ++k) {
    // Both draws always happen, so one channel's noise does not depend on the other's std.
    const double nu = standard_normal(noise), nw = standard_normal(noise);
    if (rho == 0.0) {
      log.u[k] = state.v(0) + o.noise_u * nu;
      log.w[k] = state.v(1) + o.noise_w * nw;
    } else {
      color_u = k == 0 ? nu : rho * color_u + innovation * nu;
      color_w = k == 0 ? nw : rho * color_w + innovation * nw;
      log.u[k] = state.v(0) + o.noise_u * color_u;
      log.w[k] = state.v(1) + o.noise_w * color_w;
    }
    if (want_poses) {
      const double ex = standard_normal(pose_noise), ey = standard_normal(pose_noise);
      const double ep = standard_normal(pose_noise);
      poses->x[k] = state.x + o.pose_noise_xy * ex;
      poses->y[k] = state.y + o.pose_noise_xy * ey;
      poses->psi[k] = state.psi + o.pose_noise_psi * ep;
    }
    if (k + 1 < n) {
      const double dt = log.t[k + 1] - log.t[k];
      if (o.delay_s == 0.0) {
        state = rk4_piece(phi, state, log.u_ref[k], log.w_ref[k], dt,
                          substep_count(dt, o.max_step_s), want_poses);
      } else {
        // The delayed command changes at t_j + delay inside the interval (the
        // convention of identification.hpp's delay_commands).
        double start = 0.0;
        while (true) {
          const bool change = j + 1 < n && log.t[j + 1] + o.delay_s <= log.t[k + 1];
          const double end =
              change ? std::max(start, std::min(dt, log.t[j + 1] + o.delay_s - log.t[k])) : dt;
          if (end > start)
            state = rk4_piece(phi, state, log.u_ref[j], log.w_ref[j], end - start,
                              substep_count(end - start, o.max_step_s), want_poses);
          if (!change) break;
          start = end;
          ++j;
        }
      }
      if (!state.v.allFinite())
        throw RunFailure("excitation: the simulated velocities are not finite at t = " +
                         std::to_string(log.t[k + 1]) + " s (check phi)");
    }
  }
  return log;
}

}  // namespace formtune::identification
