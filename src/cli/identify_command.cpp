// formtune identify LOG.csv... [--validate LOG.csv...] [--out ROBOT.yaml] [--json]
//   [--report DIR] [--method output-error|equation-error] [--fix phi3=0 ...]
//   [--loss none|huber|cauchy] [--loss-scale X]
// Fits the dynamic parameters phi of docs/model.md §1 to logs in the format of docs/formats.md §4.
// Ctrl-C stops the fit; the best estimate so far is still reported (interrupted),
// and --out is not written. Ctrl-C while the --report directory is written
// abandons it: DIR is left as it was (exit 130; docs/formats.md §8.2).
#include <glog/logging.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <cstdio>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli/command.hpp"
#include "cli/interrupt.hpp"
#include "cli/option_checks.hpp"
#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/identification_log.hpp"
#include "formtune/formats/pose_log_file.hpp"
#include "formtune/formats/identification_json.hpp"
#include "formtune/reports/identification_report.hpp"
#include "formtune/reports/report_directory.hpp"
#include "formtune/formats/identified_robot.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/tuning/identification/identification.hpp"

namespace formtune::cli {
namespace {

using identification::IdentificationReport;

std::string fmt(double v, int precision = 6) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

std::string pct(const std::optional<double>& v) {
  if (!v) return "n/a (constant signal)";
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << *v << " %";
  return s.str();
}

void write_fit_line(std::ostream& out, const char* label, const identification::FitQuality& q) {
  out << label << " (" << q.files.size() << (q.files.size() == 1 ? " log, " : " logs, ")
      << q.samples << " samples): u NRMSE " << pct(q.u.nrmse_pct) << ", w NRMSE "
      << pct(q.w.nrmse_pct) << "\n"
      << "    residual (simulated - measured): u rms " << fmt(q.u.rms, 3) << " m/s, mean "
      << fmt(q.u.mean, 2) << ", max |.| " << fmt(q.u.max_abs, 3) << ", " << q.u.outliers
      << " beyond 4 sigma; w rms " << fmt(q.w.rms, 3) << " rad/s, mean " << fmt(q.w.mean, 2)
      << ", max |.| " << fmt(q.w.max_abs, 3) << ", " << q.w.outliers << " beyond 4 sigma\n";
}

/// Warnings on stderr (the result stands): sampling or time constants that
/// suggest a log in other units than seconds, m/s and rad/s.
void warn_if_implausible(const std::vector<IdentificationLog>& logs,
                         const IdentificationReport& r) {
  for (const auto& log : logs) {
    if (log.t.size() < 2) continue;
    const double span = log.t.back() - log.t.front();
    const double step = span / static_cast<double>(log.t.size() - 1);
    if (step > 1.0 || span > 1e5)
      std::cerr << "formtune identify: warning: " << log.source << ": mean sample step "
                << fmt(step, 3) << " s over " << fmt(span, 3)
                << " s; is t in seconds (not milliseconds)?\n";
  }
  // phi1, phi2 are the velocity time constants [s] of docs/model.md §1.
  for (int i = 0; i < 2; ++i)
    if (r.phi[i] > 60.0 || r.phi[i] < 1e-4)
      std::cerr << "formtune identify: warning: " << kPhiNames[i] << " = " << fmt(r.phi[i], 4)
                << " s is an implausible time constant for a wheeled robot; check the units of t, "
                   "u and w\n";
}

std::string pvalue(double p) {
  std::ostringstream s;
  s << std::setprecision(2) << p;
  return s.str();
}

void write_adequacy_line(std::ostream& out, const identification::FitQuality& q) {
  const auto& a = q.adequacy;
  // The verdict is Holm's over the lags of both channels (identification.hpp
  // Adequacy); Ljung-Box's portmanteau is shown beside it.
  const std::size_t rejected = a.u.rejected_lags.size() + a.w.rejected_lags.size();
  out << "    adequacy: residuals " << (a.white ? "white" : "NOT white") << " (Holm over "
      << a.hypotheses << " lags of u and w, level " << a.alpha << ": ";
  if (!a.white) out << rejected << (rejected == 1 ? " lag" : " lags") << " rejected, ";
  out << "smallest adjusted p " << pvalue(a.p_value);
  if (!a.p_value_channel.empty()) out << " at " << a.p_value_channel << " lag " << a.p_value_lag;
  out << "; Ljung-Box, " << a.lags << " lags: u Q " << fmt(a.u.ljung_box_q, 4) << " p "
      << pvalue(a.u.p_value) << ", w Q " << fmt(a.w.ljung_box_q, 4) << " p " << pvalue(a.w.p_value)
      << ")";
  const identification::CrossCorrelation* worst = nullptr;
  for (const auto& c : a.cross)
    if (!worst || c.max_abs > worst->max_abs) worst = &c;
  out << ", " << (a.uncorrelated_with_commands ? "uncorrelated with" : "CORRELATED with")
      << " the commands";
  if (worst)
    out << " (largest |r| " << fmt(worst->max_abs, 2) << ": " << worst->residual << " vs "
        << worst->command << " at lag " << worst->max_lag << ", band " << fmt(a.band, 2) << ")";
  out << "\n";
}

void write_report(std::ostream& out, const IdentificationReport& r) {
  out << "formtune identify: " << identification::method_name(r.method) << ", "
      << r.fit.files.size() << (r.fit.files.size() == 1 ? " log, " : " logs, ") << r.samples
      << " samples, loss " << identification::loss_name(r.loss);
  if (r.loss != identification::Loss::kNone) out << " (scale " << fmt(r.loss_scale, 4) << " sigma)";
  if (!r.ok()) out << "  [INTERRUPTED: best estimate so far]";
  out << "\n\n";
  // When the residuals are not white, the white-noise intervals are too narrow:
  // the honest (sandwich) ones are printed beside them.
  const bool honest = r.honest && !r.fit.adequacy.white;
  auto interval = [](const std::pair<double, double>& ci) {
    return "[" + fmt(ci.first) + ", " + fmt(ci.second) + "]";
  };
  out << "  parameter      estimate     std error   95% interval";
  if (honest) out << " (white noise)      " << r.honest->method << " 95% interval";
  out << "\n";
  for (int i = 0; i < 6; ++i) {
    out << "  " << std::left << std::setw(8) << kPhiNames[i] << std::right << std::setw(14)
        << fmt(r.phi[i]);
    if (r.fixed[i]) {
      out << "   fixed\n";
    } else if (r.std_error[i]) {
      const bool weak = std::find(r.unidentifiable.begin(), r.unidentifiable.end(), kPhiNames[i]) !=
                        r.unidentifiable.end();
      out << std::setw(14) << fmt(*r.std_error[i], 3) << "   ";
      if (honest) {
        out << std::left << std::setw(34) << interval(*r.ci95[i]) << std::right
            << (r.honest->ci95[i] ? interval(*r.honest->ci95[i]) : std::string("-"));
      } else {
        out << interval(*r.ci95[i]);
      }
      out << (weak ? "  barely determined" : "") << "\n";
    } else {
      out << "   unidentifiable (held at its start value)\n";
    }
  }
  if (r.delay_s) {
    out << "  " << std::left << std::setw(8) << "delay_s" << std::right << std::setw(14)
        << fmt(*r.delay_s);
    if (!r.delay_estimated)
      out << "   given\n";
    else if (r.delay_std_error && r.delay_ci95) {
      out << std::setw(14) << fmt(*r.delay_std_error, 3) << "   ";
      if (honest && r.honest->delay_ci95)
        out << std::left << std::setw(34) << interval(*r.delay_ci95) << std::right
            << interval(*r.honest->delay_ci95);
      else
        out << interval(*r.delay_ci95);
      out << "  command dead time [s]\n";
    } else
      out << "   (no interval)  command dead time [s]\n";
    if (r.delay_at_bound)
      out << "  delay_s: AT THE SEARCH BOUND " << fmt(*r.delay_s)
          << " s: the dead time may be longer than the search covers; the value and its "
             "interval are not estimates\n";
  }
  for (const auto& [name, why] : r.reasons) out << "  " << name << ": " << why << "\n";
  if (honest)
    out << "  The fit's residuals are not white, so the white-noise intervals are too narrow; the "
        << r.honest->method << " intervals (HAC sandwich covariance, Bartlett kernel, bandwidth "
        << r.honest->bandwidth << " samples) allow for their correlation.\n";
  out << "\n";
  write_fit_line(out, "fit", r.fit);
  write_adequacy_line(out, r.fit);
  if (r.validation) {
    write_fit_line(out, "validation", *r.validation);
    write_adequacy_line(out, *r.validation);
  }
  out << "noise estimate: u " << fmt(r.noise_u, 3) << " m/s, w " << fmt(r.noise_w, 3)
      << " rad/s; normalized residual variance " << fmt(r.residual_variance, 4) << "\n\n";
  out << "correlation:\n       ";
  for (int i = 0; i < 6; ++i) out << std::setw(8) << kPhiNames[i];
  out << "\n";
  for (int i = 0; i < 6; ++i) {
    out << "  " << std::left << std::setw(5) << kPhiNames[i] << std::right;
    for (int k = 0; k < 6; ++k) {
      if (r.correlation[i][k]) {
        std::ostringstream c;
        c << std::fixed << std::setprecision(3) << *r.correlation[i][k];
        out << std::setw(8) << c.str();
      } else {
        out << std::setw(8) << "-";
      }
    }
    out << "\n";
  }
  out << "\nsolver:";
  for (const auto& s : r.stages)
    out << " " << s.name << " " << s.iterations << " it (" << fmt(s.time_s, 2) << " s);";
  out << "\n";
}

std::pair<int, double> parse_fix(const std::string& text) {
  const auto eq = text.find('=');
  const std::string name = text.substr(0, eq);
  int index = -1;
  for (int i = 0; i < 6; ++i)
    if (name == kPhiNames[i]) index = i;
  if (eq == std::string::npos || index < 0)
    throw InputError("--fix " + text + ": expected NAME=VALUE with NAME one of phi1 .. phi6");
  const std::string value = text.substr(eq + 1);
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != value.size() || !std::isfinite(v))
    throw InputError("--fix " + text + ": expected a finite number after '=', got '" + value + "'");
  if (index < 2 && !(v > 0.0)) throw InputError("--fix " + text + ": " + name + " must be > 0");
  return {index, v};
}

// "A:B" with either side empty (-inf, +inf): the times [A, B) in seconds.
std::pair<double, double> parse_range(const std::string& option, const std::string& text) {
  const auto colon = text.find(':');
  auto side = [&](const std::string& v, double none) {
    if (v.empty()) return none;
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != v.size() || !std::isfinite(x))
      throw InputError(option + ": expected A:B in seconds (either may be empty), got '" + text +
                       "'");
    return x;
  };
  if (colon == std::string::npos)
    throw InputError(option + ": expected A:B in seconds (either may be empty), got '" + text +
                     "'");
  const double a = side(text.substr(0, colon), -std::numeric_limits<double>::infinity());
  const double b = side(text.substr(colon + 1), std::numeric_limits<double>::infinity());
  if (!(a < b)) throw InputError(option + ": expected A < B, got '" + text + "'");
  return {a, b};
}

// The samples of `log` with t in [a, b); the name says which part it is. None
// when no sample is in the range (a segment outside it).
std::optional<IdentificationLog> slice_log(const IdentificationLog& log, double a, double b,
                                           const std::string& what) {
  IdentificationLog out;
  out.source = log.source + " [" + what.substr(what.find(' ') + 1) + "]";
  for (std::size_t k = 0; k < log.size(); ++k) {
    if (!(log.t[k] >= a && log.t[k] < b)) continue;
    out.t.push_back(log.t[k]);
    out.u_ref.push_back(log.u_ref[k]);
    out.w_ref.push_back(log.w_ref[k]);
    out.u.push_back(log.u[k]);
    out.w.push_back(log.w[k]);
  }
  if (out.size() == 0) return std::nullopt;
  if (out.size() < kMinLogSamples)
    throw InputError(log.source + ": " + what + ": " + std::to_string(out.size()) +
                     " samples in the range, need at least " + std::to_string(kMinLogSamples));
  return out;
}

struct IdentifyArgs {
  std::vector<std::string> logs, validate, fix;
  std::string out, report, method = "output-error", loss = "none", delay, fit_range, validate_range;
  double loss_scale = 0.0, segment_s = 5.0;
  int max_iterations = 100;
  bool json = false;
};

/// The command as given (defaults left out), for the report's header.
std::string command_line(const IdentifyArgs& a) {
  std::string c = "formtune identify";
  for (const auto& l : a.logs) c += " " + l;
  if (!a.validate.empty()) {
    c += " --validate";
    for (const auto& l : a.validate) c += " " + l;
  }
  if (a.method != "output-error") c += " --method " + a.method;
  for (const auto& f : a.fix) c += " --fix " + f;
  if (a.loss != "none") c += " --loss " + a.loss;
  if (!a.delay.empty()) c += " --delay " + a.delay;
  if (!a.fit_range.empty()) c += " --fit-range " + a.fit_range;
  if (!a.validate_range.empty()) c += " --validate-range " + a.validate_range;
  if (a.loss_scale > 0.0) c += " --loss-scale " + fmt(a.loss_scale);
  if (a.segment_s != 5.0) c += " --segment " + fmt(a.segment_s);
  if (a.max_iterations != 100) c += " --max-iterations " + std::to_string(a.max_iterations);
  if (!a.out.empty()) c += " --out " + a.out;
  c += " --report " + a.report;
  return c;
}

}  // namespace

void add_identify_command(CLI::App& app, CommandList& commands) {
  auto opt = std::make_shared<IdentifyArgs>();
  CLI::App* sub = app.add_subcommand(
      "identify",
      "Identify the dynamic parameters phi (docs/model.md §1) from logs (docs/formats.md §4)");
  sub->add_option("LOG", opt->logs, "log files, fitted together (one experiment each)")->required();
  sub->add_option("--validate", opt->validate, "logs to report the fit on, not fitted");
  sub->add_option("--out", opt->out, "write the identified-robot YAML file");
  sub->add_flag("--json", opt->json, "print one JSON object instead of tables");
  sub->add_option(
      "--report", opt->report,
      "write DIR/report.md with the parameter table, fit quality and figures (gnuplot)");
  sub->add_option("--method", opt->method, "output-error (default) or equation-error")
      ->check(CLI::IsMember({"output-error", "equation-error"}));
  sub->add_option("--fix", opt->fix, "hold a parameter, e.g. --fix phi3=0 (repeatable)");
  sub->add_option("--loss", opt->loss, "robust loss: none (default), huber, cauchy")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  sub->add_option(
         "--loss-scale", opt->loss_scale,
         "robust-loss scale in noise standard deviations (default huber 1.345, cauchy 2.385)")
      ->check(number_above(0.0));
  sub->add_option("--segment", opt->segment_s,
                  "output error: multiple-shooting segment length [s] (default 5)")
      ->check(number_above(0.0));
  sub->add_option("--max-iterations", opt->max_iterations, "per solver stage (default 100)")
      ->check(whole_number_at_least(1));
  sub->add_option("--fit-range", opt->fit_range,
                  "fit only the samples with t in [A, B) s of each LOG (A:B, either may be empty)");
  sub->add_option("--validate-range", opt->validate_range,
                  "validate only the samples with t in [A, B) s of each --validate log");
  sub->add_option("--delay", opt->delay,
                  "command dead time: auto (estimated with phi, output error) or SECONDS (held); "
                  "default none");

  commands.push_back(
      {sub, [opt]() -> int {
         identification::IdentificationSettings options;
         options.method = opt->method == "equation-error" ? identification::Method::kEquationError
                                                          : identification::Method::kOutputError;
         options.loss = opt->loss == "huber"    ? identification::Loss::kHuber
                        : opt->loss == "cauchy" ? identification::Loss::kCauchy
                                                : identification::Loss::kNone;
         options.loss_scale = opt->loss_scale;
         options.shooting_segment_s = opt->segment_s;
         options.max_iterations = opt->max_iterations;
         std::array<std::string, 6> fixed_by;  // the --fix that holds each parameter
         for (const auto& f : opt->fix) {
           const auto [index, value] = parse_fix(f);
           if (!fixed_by[index].empty())
             throw InputError("--fix " + f + ": " + kPhiNames[index] +
                              " is already held by --fix " + fixed_by[index] +
                              " (give each parameter once)");
           fixed_by[index] = f;
           options.fixed[index] = value;
         }
         if (opt->delay == "auto") {
           if (options.method == identification::Method::kEquationError)
             throw InputError(
                 "--delay auto: the dead time is estimated by output error only (drop "
                 "--method equation-error or give --delay SECONDS)");
           options.estimate_delay = true;
         } else if (!opt->delay.empty()) {
           std::size_t used = 0;
           double v = -1.0;
           try {
             v = std::stod(opt->delay, &used);
           } catch (const std::exception&) {
             used = 0;
           }
           if (used == 0 || used != opt->delay.size() || !std::isfinite(v) || v < 0.0 ||
               v > options.max_delay_s)
             throw InputError("--delay: expected auto or a number of seconds in [0, " +
                              fmt(options.max_delay_s) + "], got '" + opt->delay + "'");
           options.delay_s = v;
         }
         std::vector<IdentificationLog> logs, validation;
         // A log with a segment column (log from-poses) is several experiments.
         for (const auto& path : opt->logs)
           for (auto& part : read_identification_logs(path)) logs.push_back(std::move(part));
         for (const auto& path : opt->validate)
           for (auto& part : read_identification_logs(path)) validation.push_back(std::move(part));
         // No output may be one of the logs or the other output, and the
         // report directory, which the report replaces whole, may hold none.
         ReportRunFiles files;
         for (const auto& path : opt->logs) files.input(path, "log");
         for (const auto& path : opt->validate) files.input(path, "validation log");
         files.output(opt->out, "robot file", "--out");
         files.report_directory(opt->report, "--report");
         files.check();
         std::optional<ReportDirectory> report_dir;
         if (!opt->report.empty()) report_dir.emplace(opt->report, "--report");
         auto cut = [](std::vector<IdentificationLog>& set, const std::string& option,
                       const std::string& range) {
           const auto [a, b] = parse_range(option, range);
           std::vector<IdentificationLog> kept;
           for (const auto& log : set)
             if (auto part = slice_log(log, a, b, option + " " + range))
               kept.push_back(std::move(*part));
           if (kept.empty())
             throw InputError(option + " " + range + ": no sample of the logs is in the range");
           set = std::move(kept);
         };
         if (!opt->fit_range.empty()) cut(logs, "--fit-range", opt->fit_range);
         if (!opt->validate_range.empty()) {
           if (validation.empty()) throw InputError("--validate-range: no --validate log to cut");
           cut(validation, "--validate-range", opt->validate_range);
         }
         // Progress for long fits, only on a terminal.
         const bool tty = isatty(STDERR_FILENO) != 0;
         bool progress_shown = false;
         identification::IdentifyOptions run;
         if (tty)
           run.progress = [&progress_shown](const identification::Progress& p) {
             if (p.elapsed_s < 1.0) return;
             std::fprintf(stderr, "\rformtune identify: %s, iteration %d, cost %.6g (%.1f s)   ",
                          p.stage.c_str(), p.iteration, p.cost, p.elapsed_s);
             progress_shown = true;
           };
         run.stop = &interrupt_flag();
         // Ceres reports through glog; the report says what matters, so keep stderr quiet.
         FLAGS_minloglevel = google::GLOG_FATAL;
         auto end_progress = [&progress_shown](bool interrupted) {
           if (progress_shown) std::fprintf(stderr, "\r%80s\r", "");
           if (interrupted)
             std::cerr << "formtune identify: interrupted; reporting the best estimate so far\n";
         };
         IdentificationReport report;
         try {
           const InterruptGuard interrupt;
           // Refuses a log that needs too many integration substeps (InputError,
           // exit 2) and an estimate that cannot be simulated on the logs
           // (UnsimulableEstimate, a RunFailure: exit 1).
           report = identification::identify(logs, validation, options, run);
         } catch (const identification::UnsimulableEstimate& e) {
           end_progress(e.interrupted());
           throw;
         }
         const bool interrupted = !report.ok();
         end_progress(interrupted);
         warn_if_implausible(logs, report);

         // An interrupted fit is reported, but no robot file is written: it would
         // read like a finished identification wherever it is used.
         const std::string out = interrupted ? std::string() : opt->out;
         if (interrupted && !opt->out.empty())
           std::cerr << "formtune identify: " << opt->out
                     << " not written: the fit was interrupted\n";
         if (!out.empty()) write_identified_robot(out, identified_robot_of(report));
         if (!opt->report.empty()) {
           IdentificationReportOptions ro;
           ro.command = command_line(*opt);
           ro.robot_file = out;
           // Ctrl-C while the report is written: abandoned, DIR as it was.
           const InterruptGuard interrupt;
           report_dir->stop_on(&interrupt_flag());
           try {
             write_identification_report(report, ro, *report_dir);
           } catch (const ReportInterrupted& e) {
             std::cerr << "formtune identify: " << io::one_line(e.what()) << "\n";
             return 130;
           }
         }
         if (opt->json) {
           std::cout << identification_json(report, out).dump(2) << "\n";
         } else {
           write_report(std::cout, report);
           if (!out.empty()) std::cout << "wrote " << out << "\n";
           if (!opt->report.empty())
             std::cout << "wrote " << (std::filesystem::path(opt->report) / "report.md").string()
                       << "\n";
         }
         return interrupted ? 130 : 0;
       }});
}

}  // namespace formtune::cli
