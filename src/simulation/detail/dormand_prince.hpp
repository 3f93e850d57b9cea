// Dormand–Prince 5(4) with error control, on a fixed-size state, for the
// sampled mode's plant-plus-metrics between samples (docs/model.md §5).
//
// Why not ARKODE's ERKStep with the same table: on the 34 states of the
// sampled loop the N_Vector machinery (one library call per vector operation,
// 7 stages) cost more than the right-hand side itself (perf, paper-exp1
// pd-smcv Ts = 0.1: ~55% of the time in N_V* functions), and its restart after
// a step truncated at the sample time planned the next first step from that
// truncated step (20% of the attempted steps rejected). This is the same
// method — Dormand & Prince (1980), the coefficients of ARKODE's
// DORMAND_PRINCE_7_4_5 — with the same error test (WRMS norm of the embedded
// error with weights 1 / (rtol |y_n| + atol) over every component, the metric
// integrals included, accepted when <= 1), plus FSAL (6 evaluations per
// accepted step), a PI step-size controller (Hairer, Nørsett & Wanner,
// Solving ODEs I, II.4; DOPRI5's constants) and a stop time reached by
// splitting the remainder evenly instead of leaving a sliver.
//
// Why not Boost.Odeint's runge_kutta_dopri5 either (a well-kept header-only
// library): benchmarks/integrator_bench.cpp runs the same sampled episodes
// with it (same error weights, in its max norm), `build/formtune_bench
// --benchmark_filter='Odeint|Episode/exp1/(pd|pd_smcv|smc_di)/sampled'`:
// CPU 2.91 / 11.5 / 2.91 ms against ours 1.00 / 5.76 / 0.93 ms for pd /
// pd-smcv / smc-di (2.0–3.1x; the ISE sums agree to 1e-9), mostly because
// integrate_adaptive restarts every sample from a fixed first step where this
// one carries the step it planned (2.5x the steps on pd), and its max norm is
// stricter. Far outside 20%, so we keep this one, with its own test suite
// (tests/simulation/dormand_prince_test.cpp).
#pragma once

#include <array>
#include <cstddef>
#include <type_traits>
#include <vector>
#include <cmath>
#include <limits>

#include "formtune/models/formation.hpp"  // scalar_value

namespace formtune::detail {

/// On the scalar S: double for the simulation; a ceres::Jet for the exact
/// gradient of the sampled mode (sensitivity.cpp), where the error test and
/// the step sizes are computed from the values only, so every step size and
/// accept decision is a constant of the run and the dual parts are the exact
/// derivative of the discrete map those steps define.
///
/// N = kDynamicStates sizes the state at construction (the N-robot loop's
/// 11 N + 1 states): its vectors are allocated there once, never while
/// stepping.
inline constexpr int kDynamicStates = -1;

/// The state's storage: a fixed array, or a vector sized at construction
/// (a specialization, so that std::array<S, -1> is never formed).
template <int N, typename S>
struct DormandPrinceState {
  using type = std::array<S, N>;
};
template <typename S>
struct DormandPrinceState<kDynamicStates, S> {
  using type = std::vector<S>;
};

template <int N, typename S = double>
class DormandPrince {
 public:
  using State = typename DormandPrinceState<N, S>::type;

  enum class Status { kOk, kRhsFailed, kTooManySteps, kStepTooSmall };

  DormandPrince(double rtol, double atol, long max_steps_per_call, int size = N)
      : rtol_(rtol),
        atol_(atol),
        max_steps_(max_steps_per_call),
        n_(N == kDynamicStates ? size : N) {
    if constexpr (N == kDynamicStates)
      for (State* v : {&y_, &y_new_, &err_, &k1_, &k2_, &k3_, &k4_, &k5_, &k6_, &k7_})
        v->assign(static_cast<std::size_t>(n_), S(0.0));
  }

  int size() const { return count(); }

  State& y() { return y_; }
  const State& y() const { return y_; }
  double t() const { return t_; }
  long steps() const { return steps_; }
  long rhs_evaluations() const { return rhs_evals_; }
  long rejected_steps() const { return rejected_; }
  long restarts() const { return restarts_; }

  /// Starts a new segment at t from the current y (the right-hand side may
  /// have jumped: the first stage is evaluated afresh). The first step is
  /// the one planned at the end of the previous segment, or an estimate.
  void restart(double t) {
    t_ = t;
    fsal_valid_ = false;
    ++restarts_;
  }

  /// Integrates to t_stop exactly with rhs(t, y, ydot) -> bool.
  template <typename Rhs>
  Status advance(double t_stop, Rhs&& rhs) {
    return advance(t_stop, rhs, [](double, const State&, const State&) {});
  }
  /// The same, calling on_step(t, y, ydot) after each accepted step with the
  /// step's end, the state there and its derivative (the FSAL stage), and
  /// at the start of a segment with its first derivative (a step of length 0).
  template <typename Rhs, typename OnStep>
  Status advance(double t_stop, Rhs&& rhs, OnStep&& on_step) {
    if (!fsal_valid_) {
      if (!rhs(t_, y_.data(), k1_.data())) return Status::kRhsFailed;
      ++rhs_evals_;
      fsal_valid_ = true;
      on_step(t_, y_, k1_);
    }
    if (!(h_ > 0.0)) h_ = initial_step(t_stop);
    long taken = 0;
    bool last_rejected = false;
    while (t_ < t_stop) {
      if (++taken > max_steps_) return Status::kTooManySteps;
      const double remaining = t_stop - t_;
      double h = h_;
      bool lands = false;
      if (h >= remaining) {
        h = remaining;
        lands = true;
      } else if (h > 0.5 * remaining) {
        h = 0.5 * remaining;  // two even steps rather than a full one and a sliver
      }
      if (h < 16.0 * std::numeric_limits<double>::epsilon() * std::abs(t_) || !(h > 0.0))
        return Status::kStepTooSmall;

      const double err = try_step(t_, h, rhs);
      if (err < 0.0) return Status::kRhsFailed;
      if (err <= 1.0) {
        // Accept. PI controller: fac = safety err^-alpha err_prev^beta.
        const double fac =
            kSafety * std::pow(std::max(err, 1e-10), -kAlpha) * std::pow(err_prev_, kBeta);
        double h_next;
        if (h < h_) {
          // Shortened to reach t_stop: its error still predicts the step the
          // tolerance allows (err ~ h^5), so do not let the sliver cap it.
          h_next = std::min(h * std::max(kFacMin, fac), kFacMax * h_);
        } else {
          h_next = h * std::min(kFacMax, std::max(kFacMin, fac));
        }
        if (last_rejected) h_next = std::min(h_next, h);
        err_prev_ = std::max(err, 1e-4);
        t_ = lands ? t_stop : t_ + h;
        y_ = y_new_;
        k1_ = k7_;  // FSAL
        ++steps_;
        on_step(t_, y_, k1_);
        h_ = h_next;
        last_rejected = false;
      } else {
        const double fac = std::max(kFacMin, kSafety * std::pow(err, -kAlpha));
        h_ = h * fac;
        ++rejected_;
        last_rejected = true;
      }
    }
    return Status::kOk;
  }

 private:
  /// N when fixed (the loops keep their compile-time bound), else the size.
  int count() const {
    if constexpr (N == kDynamicStates)
      return n_;
    else
      return N;
  }

  static constexpr double kSafety = 0.9, kFacMin = 0.2, kFacMax = 10.0;
  static constexpr double kBeta = 0.04, kAlpha = 0.2 - 0.75 * kBeta;

  double wrms(const State& v) const {
    double sum = 0.0;
    for (int i = 0; i < count(); ++i) {
      const double w = scalar_value(v[i]) / (rtol_ * std::abs(scalar_value(y_[i])) + atol_);
      sum += w * w;
    }
    return std::sqrt(sum / count());
  }

  /// One Dormand–Prince step from (t, y_) with k1_ = f(t, y_): fills y_new_,
  /// k7_ = f(t + h, y_new_) and returns the error norm (< 0 if rhs failed).
  template <typename Rhs>
  double try_step(double t, double h, Rhs& rhs) {
    constexpr double a21 = 1.0 / 5.0;
    constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
    constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
    constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0,
                     a54 = -212.0 / 729.0;
    constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0,
                     a64 = 49.0 / 176.0, a65 = -5103.0 / 18656.0;
    constexpr double b1 = 35.0 / 384.0, b3 = 500.0 / 1113.0, b4 = 125.0 / 192.0,
                     b5 = -2187.0 / 6784.0, b6 = 11.0 / 84.0;
    // e = b (order 5) - b* (order 4).
    constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0,
                     e5 = -17253.0 / 339200.0, e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
    State& z = y_new_;
    for (int i = 0; i < count(); ++i) z[i] = y_[i] + h * a21 * k1_[i];
    if (!rhs(t + 0.2 * h, z.data(), k2_.data())) return -1.0;
    for (int i = 0; i < count(); ++i) z[i] = y_[i] + h * (a31 * k1_[i] + a32 * k2_[i]);
    if (!rhs(t + 0.3 * h, z.data(), k3_.data())) return -1.0;
    for (int i = 0; i < count(); ++i)
      z[i] = y_[i] + h * (a41 * k1_[i] + a42 * k2_[i] + a43 * k3_[i]);
    if (!rhs(t + 0.8 * h, z.data(), k4_.data())) return -1.0;
    for (int i = 0; i < count(); ++i)
      z[i] = y_[i] + h * (a51 * k1_[i] + a52 * k2_[i] + a53 * k3_[i] + a54 * k4_[i]);
    if (!rhs(t + (8.0 / 9.0) * h, z.data(), k5_.data())) return -1.0;
    for (int i = 0; i < count(); ++i)
      z[i] = y_[i] + h * (a61 * k1_[i] + a62 * k2_[i] + a63 * k3_[i] + a64 * k4_[i] + a65 * k5_[i]);
    if (!rhs(t + h, z.data(), k6_.data())) return -1.0;
    for (int i = 0; i < count(); ++i)
      z[i] = y_[i] + h * (b1 * k1_[i] + b3 * k3_[i] + b4 * k4_[i] + b5 * k5_[i] + b6 * k6_[i]);
    if (!rhs(t + h, z.data(), k7_.data())) return -1.0;
    rhs_evals_ += 6;
    State& err = err_;
    for (int i = 0; i < count(); ++i)
      err[i] =
          h * (e1 * k1_[i] + e3 * k3_[i] + e4 * k4_[i] + e5 * k5_[i] + e6 * k6_[i] + e7 * k7_[i]);
    return wrms(err);
  }

  /// The first step: h0 = 0.01 |y| / |f| in the error weights (the first
  /// estimate of Hairer's starting-step algorithm, Solving ODEs I, II.4,
  /// without its second, Euler-step refinement: a too-large h0 is simply
  /// rejected and shrunk by the controller), 1e-6 s when either norm is tiny.
  double initial_step(double t_stop) const {
    const double d0 = wrms(y_), d1 = wrms(k1_);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    return std::min(h0, t_stop - t_);
  }

  double rtol_, atol_;
  long max_steps_;
  int n_;  ///< the state's size (N, or the constructor's)
  State y_{}, y_new_{}, err_{};
  State k1_{}, k2_{}, k3_{}, k4_{}, k5_{}, k6_{}, k7_{};
  double t_ = 0.0;
  double h_ = 0.0;
  double err_prev_ = 1e-4;
  bool fsal_valid_ = false;
  long steps_ = 0, rhs_evals_ = 0, rejected_ = 0, restarts_ = 0;
};

}  // namespace formtune::detail
