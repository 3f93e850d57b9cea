// The identification driver (identification.hpp): equation error, then (for
// output error) multiple and single shooting, the identifiability screening,
// the covariance, and the fit quality on the fitting and validation logs.
#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>
#include <string>

#include "formtune/models/errors.hpp"
#include "formtune/tuning/identification/fit_quality.hpp"
#include "formtune/tuning/identification/honest_covariance.hpp"
#include "formtune/tuning/identification/identifiability.hpp"
#include "formtune/tuning/identification/identification.hpp"
#include "formtune/tuning/identification/identifier.hpp"
#include "formtune/tuning/identification/log_integrator.hpp"

namespace formtune::identification {
namespace {

using namespace detail;

void check_logs(const std::vector<IdentificationLog>& logs, const char* what) {
  for (const auto& log : logs) {
    const std::size_t n = log.t.size();
    if (log.u_ref.size() != n || log.w_ref.size() != n || log.u.size() != n || log.w.size() != n)
      throw InputError(log.source + ": the log's columns differ in length");
    if (n < kMinLogSamples)
      throw InputError(log.source + ": too few samples for " + what + ": " + std::to_string(n) +
                       ", need at least " + std::to_string(kMinLogSamples));
    for (std::size_t k = 1; k < n; ++k)
      if (!(log.t[k] > log.t[k - 1]))
        throw InputError(log.source + ": sample " + std::to_string(k) + ": t is not increasing");
  }
}

/// The number as the program's messages print it: `precision` significant digits.
std::string number(double v, int precision) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

/// Every fit iteration integrates each interval with RK4 substeps of at most
/// max_step_s: a huge gap would hang it. Refused up front.
void check_substeps(const std::vector<IdentificationLog>& logs, double max_step_s) {
  for (const auto& log : logs) {
    double substeps = 0.0;
    for (std::size_t k = 0; k + 1 < log.t.size(); ++k)
      substeps += std::ceil((log.t[k + 1] - log.t[k]) / max_step_s);
    if (substeps > kMaxLogSubsteps)
      throw InputError(log.source + ": its " + number(log.t.back() - log.t.front(), 6) +
                       " s need " + number(substeps, 3) + " integration substeps of at most " +
                       number(max_step_s, 3) + " s, more than the limit of " +
                       number(kMaxLogSubsteps, 3) +
                       " per log (a gap or a time unit other than seconds?)");
  }
}

/// An estimate whose simulation of the logs is not finite cannot be reported.
void check_simulable(const IdentificationReport& r) {
  auto finite = [](const ChannelFit& c) {
    return std::isfinite(c.rms) && std::isfinite(c.mean) && std::isfinite(c.max_abs) &&
           (!c.nrmse_pct || std::isfinite(*c.nrmse_pct));
  };
  std::vector<const FitQuality*> sets = {&r.fit};
  if (r.validation) sets.push_back(&*r.validation);
  for (const auto* q : sets)
    for (const auto& log : q->logs) {
      bool ok = finite(log.u) && finite(log.w);
      for (std::size_t k = 0; ok && k < log.u_simulated.size(); ++k)
        ok = std::isfinite(log.u_simulated[k]) && std::isfinite(log.w_simulated[k]);
      if (!ok || !r.phi.allFinite()) {
        std::string phi;
        for (int i = 0; i < 6; ++i) phi += (i ? ", " : "[") + number(r.phi[i], 4);
        throw UnsimulableEstimate(
            "the estimate phi = " + phi + "] cannot be simulated on " + log.source +
                ": its simulated velocities are not finite (check the log's sampling and units)",
            r.status == IdentificationStatus::kInterrupted);
      }
    }
}

}  // namespace

std::vector<Velocity> simulate_log(const Phi& phi, const IdentificationLog& log, const Velocity& x0,
                                   double max_step_s, double delay_s) {
  if (delay_s > 0.0) {
    PreparedLog p(log);
    p.size_substeps(max_step_s);
    std::vector<Velocity> out(log.size());
    Velocity x = x0;
    std::size_t j = delayed_command_row(log.t, 0, delay_s);
    for (std::size_t k = 0; k < log.size(); ++k) {
      out[k] = x;
      if (k + 1 < log.size()) x = delayed_interval<double>(p, k, phi, x, delay_s, j);
    }
    return out;
  }
  std::vector<Velocity> out(log.size());
  Velocity x = x0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    out[k] = x;
    if (k + 1 < log.size()) {
      const double dt = log.t[k + 1] - log.t[k];
      x = rk4_interval<double, double>(phi, x, log.u_ref[k], log.w_ref[k], dt,
                                       substep_count(dt, max_step_s));
    }
  }
  return out;
}

IdentificationLog delay_commands(const IdentificationLog& log, double delay_s) {
  IdentificationLog out = log;
  std::size_t j = 0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    while (j + 1 < log.size() && log.t[j + 1] + delay_s <= log.t[k]) ++j;
    out.u_ref[k] = log.u_ref[j];
    out.w_ref[k] = log.w_ref[j];
  }
  return out;
}

IdentificationReport identify(const std::vector<IdentificationLog>& logs,
                              const std::vector<IdentificationLog>& validation,
                              const IdentificationSettings& options, const IdentifyOptions& run) {
  if (const std::string why = options.validate(); !why.empty()) throw InputError(why);
  if (logs.empty()) throw InputError("identify: no log to fit");
  check_logs(logs, "identification");
  check_logs(validation, "validation");
  check_substeps(logs, options.max_step_s);
  check_substeps(validation, options.max_step_s);

  IdentificationReport report;
  report.method = options.method;
  report.loss = options.loss;
  Identifier id(logs, options, run);
  report.loss_scale = id.loss_scale();
  for (int i = 0; i < 6; ++i) report.fixed[i] = options.fixed[i].has_value();
  for (const auto& log : logs) report.samples += log.size();

  id.equation_error();
  id.sanitize_start();
  report.equation_error_phi = id.phi();
  if (options.estimate_delay) id.profile_delay();

  // Holds the parameters the current problem cannot determine at their start
  // values, one at a time, refitting after each; returns the last information.
  std::array<bool, 6> constant{};
  double s2 = 1.0;
  std::array<bool, 6> held_practical{};
  auto screen = [&](std::unique_ptr<ceres::Problem>& problem, const auto& rebuild,
                    const std::string& stage, bool dense, bool practical) {
    Information info;
    for (int round = 0; round <= 6; ++round) {
      for (int i = 0; i < 6; ++i) constant[i] = report.fixed[i] || id.held()[i];
      info = information(*problem, id.phi_data(), constant);
      const int dof = info.residuals - info.parameters;
      s2 = dof > 0 ? 2.0 * info.cost / dof : 1.0;
      const auto bad = find_unidentifiable(info, id.phi(), s2, options.rank_tolerance, practical);
      if (!bad) break;
      id.held()[bad->first] = true;
      held_practical[bad->first] = bad->second.rfind("the data barely", 0) == 0;
      id.phi_data()[bad->first] = options.initial_guess[bad->first];
      report.reasons.emplace_back(kPhiNames[bad->first], bad->second);
      problem = rebuild();
      id.solve(*problem, stage, dense);
    }
    return info;
  };

  if (options.method == Method::kOutputError) {
    // Multiple shooting, screened: a parameter the data do not determine would
    // otherwise wander (e.g. phi2 -> 0 with no turning) and make the single-
    // shooting simulation stiff or divergent.
    auto rebuild = [&]() { return id.multiple_shooting_problem(); };
    std::unique_ptr<ceres::Problem> ms = rebuild();
    id.solve(*ms, "multiple shooting", /*dense=*/false);
    // Cheap test first: a converged fit with stable, plausible time constants
    // needs no screening here (single shooting screens again anyway).
    if (!id.plausible()) screen(ms, rebuild, "multiple shooting", false, /*practical=*/true);
    id.finish_multiple_shooting();
    // Barely determined parameters were held only to keep multiple shooting
    // from wandering; single shooting estimates them again, so that the
    // intervals of their correlated partners stay honest (marginal, not
    // conditional on a guess). They are flagged again below if still weak.
    for (int i = 0; i < 6; ++i)
      if (held_practical[i]) {
        id.held()[i] = false;
        held_practical[i] = false;
        std::erase_if(report.reasons, [&](const auto& r) { return r.first == kPhiNames[i]; });
      }
  }
  id.size_substeps();  // for the final problem (and the equation-error fit quality)

  auto build = [&]() {
    return options.method == Method::kOutputError ? id.output_error_problem()
                                                  : id.equation_error_problem();
  };
  std::unique_ptr<ceres::Problem> problem = build();
  if (options.method == Method::kOutputError) id.solve(*problem, "single shooting", /*dense=*/true);
  if (options.method == Method::kEquationError && id.equation_error_rows() == 0)
    throw InputError("identify: no sample has neighbours within the derivative window (" +
                     std::to_string(options.derivative.half_window_s) +
                     " s): the equation-error method needs denser logs");
  const Information info = screen(
      problem, build, options.method == Method::kOutputError ? "single shooting" : "equation error",
      true, /*practical=*/false);
  report.phi = id.phi();
  report.residual_variance = s2;
  if (id.delay_model()) {
    report.delay_s = id.delay();
    report.delay_estimated = id.delay_free();
    report.delay_at_bound =
        id.delay_free() && *report.delay_s >= options.max_delay_s * (1.0 - kDelayBoundTolerance);
    if (!id.delay_free()) report.delay_std_error = 0.0;
  }

  // Covariance of the free, identifiable parameters: the inverse of the
  // information matrix with the nuisance states marginalized (the Schur
  // complement S of the screening, at this estimate), which is the phi block of
  // (J^T J)^-1. S has passed the rank test, so its LDLT is the one the
  // practical screening inverts too. With a free dead time, Ceres' covariance of
  // the whole problem also gives the dead time's variance (S marginalizes it).
  std::vector<int> free;
  for (int i = 0; i < 6; ++i)
    if (!constant[i]) free.push_back(i);
  if (!free.empty() && !id.delay_free()) {
    const Eigen::MatrixXd cov =
        info.S.ldlt().solve(Eigen::MatrixXd::Identity(info.S.rows(), info.S.cols())) * s2;
    for (std::size_t a = 0; a < free.size(); ++a)
      for (std::size_t b = 0; b < free.size(); ++b) report.covariance(free[a], free[b]) = cov(a, b);
  } else if (!free.empty()) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.num_threads = 1;
    co.apply_loss_function = true;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (std::size_t a = 0; a < free.size(); ++a)
      for (std::size_t b = a; b < free.size(); ++b)
        pairs.emplace_back(&id.phi_data()[free[a]], &id.phi_data()[free[b]]);
    if (id.delay_free()) pairs.emplace_back(&id.delay(), &id.delay());
    Eigen::MatrixXd cov(free.size(), free.size());
    if (covariance.Compute(pairs, problem.get())) {
      if (id.delay_free()) {
        double v = 0.0;
        covariance.GetCovarianceBlock(&id.delay(), &id.delay(), &v);
        if (std::isfinite(v) && v >= 0.0) report.delay_std_error = std::sqrt(v * s2);
      }
      for (std::size_t a = 0; a < free.size(); ++a)
        for (std::size_t b = a; b < free.size(); ++b) {
          double v = 0.0;
          covariance.GetCovarianceBlock(&id.phi_data()[free[a]], &id.phi_data()[free[b]], &v);
          cov(a, b) = cov(b, a) = v * s2;
        }
    } else {
      // Ceres refuses a nearly singular Jacobian; the Schur complement still has
      // an inverse there (find_unidentifiable left it full rank).
      cov = info.S.completeOrthogonalDecomposition().pseudoInverse() * s2;
    }
    for (std::size_t a = 0; a < free.size(); ++a)
      for (std::size_t b = 0; b < free.size(); ++b) report.covariance(free[a], free[b]) = cov(a, b);
  }
  if (report.delay_s && report.delay_std_error)
    report.delay_ci95 =
        std::make_pair(std::max(0.0, *report.delay_s - 1.96 * *report.delay_std_error),
                       *report.delay_s + 1.96 * *report.delay_std_error);
  for (int i = 0; i < 6; ++i) {
    if (report.fixed[i]) {
      report.std_error[i] = 0.0;
      report.ci95[i] = std::make_pair(report.phi[i], report.phi[i]);
      continue;
    }
    if (id.held()[i]) continue;
    const double se = std::sqrt(std::max(report.covariance(i, i), 0.0));
    report.std_error[i] = se;
    report.ci95[i] = std::make_pair(report.phi[i] - 1.96 * se, report.phi[i] + 1.96 * se);
  }
  // Honest intervals: the sandwich covariance of the same estimate, valid for
  // coloured residuals (honest_covariance.hpp).
  // From the screening's Jacobian at this estimate (its columns: the free phi
  // in order, then the other free blocks, the dead time among them).
  {
    std::vector<std::size_t> groups;
    if (options.method == Method::kOutputError)
      for (const auto& log : logs) groups.push_back(log.size());
    const auto delay_block = std::find(info.blocks.begin(), info.blocks.end(), &id.delay());
    if (!free.empty() || id.delay_free())
      if (const auto nw =
              newey_west(info.jacobian, info.residual_values, info.block_sizes, groups)) {
        IdentificationReport::Honest h;
        h.method = "newey-west";
        h.bandwidth = nw->bandwidth;
        for (std::size_t a = 0; a < free.size(); ++a) {
          const int i = free[a];
          const double se = std::sqrt(std::max(nw->covariance(a, a), 0.0));
          h.std_error[i] = se;
          h.ci95[i] = std::make_pair(report.phi[i] - 1.96 * se, report.phi[i] + 1.96 * se);
        }
        for (int i = 0; i < 6; ++i)
          if (report.fixed[i]) {
            h.std_error[i] = 0.0;
            h.ci95[i] = std::make_pair(report.phi[i], report.phi[i]);
          }
        if (id.delay_free() && delay_block != info.blocks.end()) {
          const int c = nw->offsets[delay_block - info.blocks.begin()];
          const double se = std::sqrt(std::max(nw->covariance(c, c), 0.0));
          h.delay_std_error = se;
          h.delay_ci95 =
              std::make_pair(std::max(0.0, id.delay() - 1.96 * se), id.delay() + 1.96 * se);
        }
        report.honest = h;
      }
  }
  // Barely determined: estimated, with its (wide) interval, but flagged.
  for (int i = 0; i < 6; ++i) {
    if (constant[i] || !report.std_error[i]) continue;
    const double half = 1.96 * *report.std_error[i];
    if (half > std::max(std::abs(report.phi[i]), kPracticalScale))
      report.reasons.emplace_back(kPhiNames[i], barely_determined(i, half));
  }
  for (int i = 0; i < 6; ++i)
    if (id.held()[i] || std::any_of(report.reasons.begin(), report.reasons.end(),
                                    [&](const auto& r) { return r.first == kPhiNames[i]; }))
      report.unidentifiable.push_back(kPhiNames[i]);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      if (constant[i] || constant[j]) continue;
      const double den = std::sqrt(report.covariance(i, i) * report.covariance(j, j));
      if (den > 0.0 && std::isfinite(den))
        report.correlation[i][j] =
            i == j ? 1.0 : std::clamp(report.covariance(i, j) / den, -1.0, 1.0);
    }

  // Fit quality by simulation on the fitting logs (initial states fitted) and on
  // the validation logs (their initial states fitted with phi held).
  if (options.method == Method::kEquationError) {
    auto& x0 = id.initial_states();
    x0.clear();
    for (const auto& p : id.prepared()) x0.push_back({p.u_s.value[0], p.w_s.value[0]});
    auto p = id.single_shooting_problem(x0, id.prepared(), true);
    id.solve(*p, "initial states", true);
  }
  report.noise_u = id.noise_u();
  report.noise_w = id.noise_w();
  report.fit = fit_quality(id, report.phi, id.prepared(), id.initial_states());
  if (!validation.empty()) {
    std::vector<PreparedLog> vp;
    std::vector<std::array<double, 2>> x0;
    for (const auto& log : validation) {
      PreparedLog p(log);
      p.size_substeps(options.max_step_s);
      x0.push_back({log.u[0], log.w[0]});
      vp.push_back(std::move(p));
    }
    auto p = id.single_shooting_problem(x0, vp, true);
    const bool was_interrupted = id.interrupted();
    if (!was_interrupted) id.solve(*p, "validation initial states", true);
    report.validation = fit_quality(id, report.phi, vp, x0);
  }
  report.stages = id.stages();
  if (id.interrupted()) {
    report.status = IdentificationStatus::kInterrupted;
    report.message = "stopped: the best estimate so far";
  }
  check_simulable(report);
  return report;
}

}  // namespace formtune::identification
