// Identification of the six dynamic parameters phi of docs/model.md §1 from logs of
// commanded and measured velocities (docs/formats.md §4), with Ceres.
//
// Model (docs/model.md §1, reference [18]):
//   udot = ( phi3 w^2 - phi4 u + u_ref) / phi1
//   wdot = (-phi5 u w - phi6 w + w_ref) / phi2
// or, linear in phi (the equation-error regressor):
//   u_ref = phi1 udot - phi3 w^2 + phi4 u,   w_ref = phi2 wdot + phi5 u w + phi6 w.
//
// Two formulations:
// * equation error — the regressor above with udot, wdot (and smoothed u, w,
//   commands) from a Savitzky–Golay fit on the irregular time grid; linear in phi,
//   one Gauss–Newton step. Fast, but biased by the noise in the regressors; it is
//   the start of the output-error fit.
// * output error (default) — simulate (u, w) over each log interval under the
//   zero-order-held commands (RK4, substeps no longer than `max_step_s`), and fit
//   the simulated velocities to the measured ones, with Ceres automatic
//   differentiation through log_integrator.hpp (the model of models/robot.hpp).
//   This is the maximum-likelihood estimate under white measurement noise.
//   Stage 1 is multiple shooting: each log is cut into segments of about
//   `shooting_segment_s`, each segment's initial (u, w) is an extra parameter, and
//   continuity between segments is a weighted residual; a bad start can then not
//   make a long simulation diverge (each segment integrates a few seconds only).
//   Stage 2 is single shooting from the stage-1 estimate — one initial state per
//   log, continuity exact — which is the exact maximum-likelihood cost and the
//   small problem the covariance is computed on.
//
// Residuals are normalized per channel by a robust estimate of the measurement
// noise (median absolute deviation), so the two channels weigh by their noise and
// the robust loss scale is in units of that noise. phi1, phi2 are kept positive
// by lower bounds.
//
// Uncertainty: ceres::Covariance of the free parameters (the initial states
// marginalized), scaled by the residual variance; standard errors, 95% intervals
// (±1.96 s.e.) and correlations. Parameters the data cannot determine are
// listed in `unidentifiable` with the reason, and the rest are still reported:
// * structurally — the fit does not depend on it, or only a combination with
//   others is seen (numerically rank-deficient information, e.g. no turning
//   hides phi3 and phi5): held at its start value (initial_guess), no standard
//   error, interval or correlation (null in JSON);
// * practically — its 95% half-width exceeds both |phi_i| and kPracticalScale:
//   estimated, with its (wide) interval, and flagged. (During multiple shooting
//   such a parameter is held too, so that it cannot wander off, e.g. phi2 -> 0;
//   single shooting frees it again so its partners' intervals stay marginal.)
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "formtune/models/errors.hpp"
#include "formtune/models/robot.hpp"
#include "formtune/tuning/identification/log.hpp"
#include "formtune/tuning/identification/savitzky_golay.hpp"

namespace formtune::identification {

enum class Method { kOutputError, kEquationError };
enum class Loss { kNone, kHuber, kCauchy };

const char* method_name(Method m);  ///< "output-error" / "equation-error"
const char* loss_name(Loss l);      ///< "none" / "huber" / "cauchy"

/// Default robust-loss scales in units of the noise standard deviation: Huber's
/// 1.345 and Cauchy's 2.385 (95% efficiency under Gaussian noise).
double default_loss_scale(Loss l);

/// Progress of a running fit, for a caller that wants to show it.
struct Progress {
  std::string stage;  ///< "equation error", "multiple shooting", "single shooting"
  int iteration = 0;
  double cost = 0.0;  ///< Ceres cost (half the sum of squared normalized residuals)
  double elapsed_s = 0.0;
};

struct IdentificationSettings {
  Method method = Method::kOutputError;
  /// Parameters held at a given value (e.g. fixed[2] = 0 for `--fix phi3=0`).
  std::array<std::optional<double>, 6> fixed{};
  Loss loss = Loss::kNone;
  /// Robust-loss scale in noise standard deviations; <= 0 means default_loss_scale.
  double loss_scale = 0.0;
  /// Start of the equation-error fit, and the value at which an unidentifiable
  /// parameter is held: unit gains, no coupling, 0.3 s time constants.
  Phi initial_guess = (Phi() << 0.3, 0.3, 0.0, 1.0, 0.0, 1.0).finished();
  /// Output error: length of the multiple-shooting segments [s] (> 0).
  double shooting_segment_s = 5.0;
  /// Output error: weight of a continuity residual relative to a measurement (> 0).
  double continuity_weight = 10.0;
  /// Output error: longest RK4 substep [s] (> 0); also at most a tenth of the
  /// fastest time constant phi1/phi4, phi2/phi6 of the equation-error estimate.
  double max_step_s = 0.01;
  /// Equation error: the Savitzky–Golay differentiator.
  SavitzkyGolaySettings derivative{2, 0.1};
  /// Command dead time [s] (docs/formats.md §4 logs hold the commands as sent):
  /// none = no dead time in the model (the default, and the fastest fit); a value
  /// >= 0 = that dead time, held; estimate_delay = estimated jointly with phi
  /// (output error only), starting from the best of a grid over [0, max_delay_s].
  std::optional<double> delay_s;
  bool estimate_delay = false;
  double max_delay_s = 1.0;  ///< upper bound of the estimated dead time (> 0)
  int max_iterations = 100;  ///< per Ceres solve (> 0)
  int num_threads = 0;       ///< Ceres threads; 0 = hardware concurrency
  /// Level of the whiteness and command-correlation tests (in (0, 1)), and their lags L.
  double adequacy_alpha = 0.01;
  int adequacy_lags = 20;
  /// Numerical rank tolerance on the eigenvalues of the scaled information matrix.
  double rank_tolerance = 1e-9;

  /// Empty if the settings are consistent; else "name: value: the rule it
  /// broke" (identify() throws InputError with it).
  std::string validate() const;
};

/// How one identify() call runs (docs/architecture.md, "Conventions"): the
/// caller's hooks, which change no number of the report.
struct IdentifyOptions {
  /// Set by the caller (e.g. a SIGINT handler) to stop the fit: the best estimate
  /// so far is reported with status interrupted. Never installs handlers.
  const std::atomic<bool>* stop = nullptr;
  /// Called after every solver iteration (from the solving thread).
  std::function<void(const Progress&)> progress;
};

/// "On the bound" for an estimated dead time: within this fraction of
/// max_delay_s below it (the bound is a box constraint of the fit, so an
/// estimate pressed against it stops a hair inside).
inline constexpr double kDelayBoundTolerance = 1e-3;

/// Absolute scale (in each parameter's units) under which a 95% half-width still
/// counts as determined even when it exceeds |phi_i| (phi3, phi5 are near 0).
inline constexpr double kPracticalScale = 0.05;

/// Fit quality of one velocity channel: simulated minus measured.
struct ChannelFit {
  std::optional<double> nrmse_pct;  ///< 100 rms(residual) / std(measured); none if std = 0
  double rms = 0.0;                 ///< [m/s] or [rad/s]
  double mean = 0.0;
  double max_abs = 0.0;
  std::size_t outliers = 0;  ///< residuals beyond 4 robust noise deviations
};

/// Whiteness of one residual channel: its autocorrelation at lags 1..L, each
/// lag's test of r_k = 0 (under white noise r_k is N(0, (n - k) / (n (n + 2)))),
/// the count outside the 95% band +-1.96/sqrt(n) of white noise, and the
/// Ljung–Box portmanteau Q = n (n + 2) sum_k r_k^2 / (n - k), chi-square with
/// L degrees of freedom (reported; the verdict is Adequacy's Holm test).
struct Whiteness {
  std::vector<double> autocorrelation;  ///< r_1 .. r_L
  std::vector<double> lag_p_values;     ///< two-sided p-value of r_1 .. r_L
  std::size_t lags_outside_band = 0;
  double ljung_box_q = 0.0;
  double p_value = 1.0;            ///< Ljung–Box's
  std::vector<int> rejected_lags;  ///< the lags the Holm test over both channels rejects
  bool white = true;               ///< rejected_lags is empty
};

/// Cross-correlation of a residual channel with a (mean-removed) command at
/// lags -L..L (lag > 0: the command leads), and the portmanteau
/// S = n sum r_l^2, chi-square with 2L + 1 degrees of freedom when the residual
/// is white and independent of the command.
struct CrossCorrelation {
  std::string residual, command;  ///< "u"/"w", "u_ref"/"w_ref"
  std::vector<double> values;     ///< lags -L..L
  double max_abs = 0.0;
  int max_lag = 0;
  double statistic = 0.0;
  double p_value = 1.0;
  bool uncorrelated = true;
};

/// Model adequacy of one log (or all of a data set): are the residuals white,
/// and independent of the commands? Each verdict is a test at level `alpha`
/// overall: a white residual is called not white, or one independent of the
/// commands correlated, with probability at most alpha.
/// - Whiteness: the family of the 2L hypotheses r_k = 0 (lags 1..L of u and
///   of w), by Holm's step-down method: sorted by p-value, the i-th (from 0)
///   is rejected while p_(i) <= alpha / (2L - i). Not white when any is.
/// - Commands: each of the 4 (residual, command) pairs' joint test at alpha / 4
///   (Bonferroni).
struct Adequacy {
  std::size_t samples = 0;
  int lags = 0;       ///< L
  double band = 0.0;  ///< 1.96 / sqrt(n)
  double alpha = 0.01;
  Whiteness u, w;
  int hypotheses = 0;           ///< 2L, the whiteness family
  double p_value = 1.0;         ///< Holm-adjusted p of the smallest lag p-value: white iff > alpha
  std::string p_value_channel;  ///< "u" or "w": where that lag is (empty: no test)
  int p_value_lag = 0;
  std::vector<CrossCorrelation> cross;  ///< (u, u_ref), (u, w_ref), (w, u_ref), (w, w_ref)
  bool white = true;                    ///< no lag of either channel rejected
  bool uncorrelated_with_commands = true;
};

/// One log's measured velocities beside the model's simulation of them, at the
/// log's samples: the plain-double instance of the templated RK4 the fit
/// differentiates (log_integrator.hpp), driven by the logged held commands from
/// the fitted initial state. Residual = simulated - measured.
struct LogFit {
  std::string source;
  std::vector<double> t_s;
  std::vector<double> u_ref, w_ref;              ///< the logged commands [m/s], [rad/s]
  std::vector<double> u_measured, w_measured;    ///< [m/s], [rad/s]
  std::vector<double> u_simulated, w_simulated;  ///< [m/s], [rad/s]
  Velocity initial_state = Velocity::Zero();     ///< fitted (u, w) at t_s[0]
  ChannelFit u, w;                               ///< this log alone
  Adequacy adequacy;                             ///< of this log's residuals
};

struct FitQuality {
  ChannelFit u, w;
  /// Over all logs of the set (pooled, no lag across logs); `white` here is the
  /// pooled test, and each log has its own in logs[i].adequacy.
  Adequacy adequacy;
  std::size_t samples = 0;
  std::vector<std::string> files;
  std::vector<LogFit> logs;  ///< per log, in the order of `files`
};

struct SolverStage {
  std::string name;
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  std::string termination;
  double time_s = 0.0;
};

/// How a fit ended (a fit that cannot be reported throws UnsimulableEstimate).
enum class IdentificationStatus {
  kOk,
  kInterrupted  ///< IdentifyOptions::stop was raised: the best estimate so far
};
const char* status_name(IdentificationStatus status);  ///< "ok", "interrupted"

struct IdentificationReport {
  IdentificationStatus status = IdentificationStatus::kOk;
  std::string message;  ///< empty when ok
  Method method = Method::kOutputError;
  Loss loss = Loss::kNone;
  double loss_scale = 0.0;
  Phi phi = Phi::Zero();
  Phi equation_error_phi = Phi::Zero();  ///< the first estimate
  /// Command dead time [s] of the model: none when the fit had none; estimated
  /// (with std error and 95% interval, clipped at 0) or given (std error 0).
  std::optional<double> delay_s;
  bool delay_estimated = false;
  /// The estimated dead time ended on its search bound max_delay_s (within
  /// kDelayBoundTolerance): the true one may be longer, so neither it nor its
  /// interval can be believed (the fit is at a constraint, not an optimum).
  bool delay_at_bound = false;
  std::optional<double> delay_std_error;
  std::optional<std::pair<double, double>> delay_ci95;
  std::array<std::optional<double>, 6> std_error{};
  std::array<std::optional<std::pair<double, double>>, 6> ci95{};
  /// Covariance of phi; rows and columns of fixed or unidentifiable parameters are 0.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  std::array<std::array<std::optional<double>, 6>, 6> correlation{};
  std::array<bool, 6> fixed{};
  /// Parameter names, in order: held ones (no std_error) and barely determined
  /// ones (std_error present, 95% half-width > max(|phi_i|, kPracticalScale)).
  std::vector<std::string> unidentifiable;
  std::vector<std::pair<std::string, std::string>> reasons;  ///< name → why
  double residual_variance = 0.0;       ///< of the normalized residuals (≈ 1 when the model fits)
  double noise_u = 0.0, noise_w = 0.0;  ///< robust noise estimates [m/s], [rad/s]
  FitQuality fit;
  std::optional<FitQuality> validation;
  /// Intervals that do not assume white residuals: the Newey–West sandwich
  /// covariance (Bartlett kernel, bandwidth by Andrews' AR(1) rule) of the same
  /// estimate. Shown beside the white-noise ones when the residuals are not white.
  struct Honest {
    std::string method;  ///< "newey-west"
    int bandwidth = 0;   ///< samples
    std::array<std::optional<double>, 6> std_error{};
    std::array<std::optional<std::pair<double, double>>, 6> ci95{};
    std::optional<double> delay_std_error;
    std::optional<std::pair<double, double>> delay_ci95;
  };
  std::optional<Honest> honest;
  std::size_t samples = 0;
  std::vector<SolverStage> stages;

  bool ok() const { return status == IdentificationStatus::kOk; }
};

/// At most this many RK4 substeps (of at most IdentificationSettings::max_step_s)
/// to simulate one log; every fit iteration simulates it again, so a log that
/// needs more (a gap, or a time unit other than seconds) is refused up front.
inline constexpr double kMaxLogSubsteps = 1e7;

/// What identify() throws when the estimate's simulation of a fitting or
/// validation log is not finite: such an estimate cannot be reported (no NaN
/// is printed, drawn or returned). A RunFailure naming the log and phi;
/// `interrupted()` says whether the fit had been stopped (the estimate was
/// the best so far).
class UnsimulableEstimate : public RunFailure {
 public:
  UnsimulableEstimate(const std::string& message, bool interrupted)
      : RunFailure(message), interrupted_(interrupted) {}
  bool interrupted() const { return interrupted_; }

 private:
  bool interrupted_ = false;
};

/// Identifies phi from the fitting logs (several logs = several experiments with
/// their own initial states, phi shared) and reports the fit on `validation`.
/// Throws InputError for invalid options or unusable logs (sizes, too short,
/// more than kMaxLogSubsteps substeps), and UnsimulableEstimate when the
/// estimate cannot be simulated on one of the logs.
IdentificationReport identify(const std::vector<IdentificationLog>& logs,
                              const std::vector<IdentificationLog>& validation,
                              const IdentificationSettings& settings,
                              const IdentifyOptions& options = {});

/// Simulated (u, w) at every sample of `log` from x0 under its held commands,
/// delayed by delay_s (docs/formats.md §4), with RK4 substeps of at most max_step_s.
std::vector<Velocity> simulate_log(const Phi& phi, const IdentificationLog& log, const Velocity& x0,
                                   double max_step_s, double delay_s = 0.0);

/// The log with its commands delayed by delay_s >= 0: row k's command is the one
/// of the last row j with t_j + delay_s <= t_k (the first row's before that).
IdentificationLog delay_commands(const IdentificationLog& log, double delay_s);

}  // namespace formtune::identification
