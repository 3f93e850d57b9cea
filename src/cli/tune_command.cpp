// formtune tune TUNING.yaml [--json] [--history FILE] [--threads N] [--max-evaluations N]
//                            [--report DIR] [--out CONTROLLER.yaml]
//                            [--resume HISTORY | --overwrite]
//
// Tunes the gains of one or more cascades (docs/tuning.md). Ctrl-C
// stops at once and still reports the best gains so far, marked interrupted
// (exit status 130); a second Ctrl-C kills the program. Ctrl-C while the
// --report directory is written abandons it (DIR as it was, exit 130, --out
// not written; docs/formats.md §8.2). A history that exists is refused unless
// the run continues it (--resume) or --overwrite says to replace it.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "cli/command.hpp"
#include "cli/interrupt.hpp"
#include "cli/option_checks.hpp"
#include "formtune/formats/controller_file.hpp"
#include "formtune/formats/tuning_history.hpp"
#include "formtune/formats/tuning_json.hpp"
#include "formtune/formats/tuning_yaml.hpp"
#include "formtune/reports/report_directory.hpp"
#include "formtune/reports/tuning_report.hpp"
#include "formtune/formats/atomic_file.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/tuning/gains/distributed.hpp"
#include "formtune/tuning/gains/tuner.hpp"

namespace formtune::cli {

namespace {

/// The default history file: next to the tuning file, "<stem>.history.csv".
std::string default_history_path(const std::string& tuning_path) {
  const std::filesystem::path p(tuning_path);
  return (p.parent_path() / (p.stem().string() + ".history.csv")).string();
}

std::string duration_text(double s) {
  std::ostringstream os;
  if (s < 60.0)
    os << static_cast<int>(s + 0.5) << " s";
  else
    os << static_cast<int>(s / 60.0) << " min " << static_cast<int>(s) % 60 << " s";
  return os.str();
}

/// One progress line on stderr, rewritten in place (only on a terminal).
class Progress {
 public:
  explicit Progress(int n_cascades)
      : n_cascades_(n_cascades), enabled_(isatty(STDERR_FILENO) != 0) {}

  void update(const tuning::EvaluationRecord& rec) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    const bool last = rec.index + 1 >= rec.max_evaluations;
    if (!last && now - last_print_ < std::chrono::milliseconds(200)) return;
    last_print_ = now;
    const double per_eval = rec.elapsed_s / (rec.index + 1);
    const int left_here = std::max(0, rec.max_evaluations - rec.index - 1);
    const int cascades_after = n_cascades_ - rec.cascade_index - 1;
    const double left_s = per_eval * (left_here + cascades_after * rec.max_evaluations);
    std::ostringstream os;
    os << "\r\033[K" << rec.controller;
    if (n_cascades_ > 1) os << " (" << rec.cascade_index + 1 << "/" << n_cascades_ << ")";
    os << "  stage " << rec.stage << " " << rec.algorithm << "  evaluation " << rec.index + 1 << "/"
       << rec.max_evaluations << "  best ";
    if (std::isfinite(rec.best_cost))
      os << rec.best_cost;
    else
      os << "-";
    os << "  at most " << duration_text(left_s) << " left";
    std::cerr << os.str() << std::flush;
    dirty_ = true;
  }
  void clear() {
    if (enabled_ && dirty_) std::cerr << "\r\033[K" << std::flush;
    dirty_ = false;
  }

 private:
  int n_cascades_;
  bool enabled_;
  bool dirty_ = false;
  std::chrono::steady_clock::time_point last_print_{};
};

/// --out: the first cascade of the ranking as a controller file
/// (docs/formats.md §6), with the tuned gains as applied to the first
/// scenario and that scenario's a, phi_model, saturation and sample time.
void write_winner(io::AtomicFile& out, const std::string& tuning_file,
                  const tuning::TuningProblem& problem,
                  const std::vector<tuning::TuningResult>& results) {
  const std::string path = out.target().string();
  const std::vector<std::string> order = tuning::ranking(results);
  const tuning::TuningResult* winner = nullptr;
  for (const auto& r : results)
    if (!order.empty() && r.controller == order.front() && (r.found || r.initial.ok())) winner = &r;
  if (!winner) {
    std::cerr << "formtune: " << path << " not written: no cascade has a usable cost\n";
    return;
  }
  const tuning::WeightedScenario& first = problem.scenarios.front();
  Scenario s = first.scenario;
  s.controller.kind = winner->kind;
  if (winner->found) s.controller.gains = winner->best_gains.front();
  ControllerFile file;
  file.config = cascade_config(s);
  file.sample_time_s = s.simulation.sample_time_s;
  std::ostringstream comment;
  comment.precision(17);
  comment << "formtune controller file (docs/formats.md §6): " << winner->controller
          << (winner->found ? ", tuned" : ", not improved (its initial gains)")
          << " by formtune tune " << tuning_file << "\n"
          << (winner->status == tuning::TuningStatus::kInterrupted
                  ? "interrupted run, best so far: "
                  : "")
          << "cost " << winner->final_cost() << " over " << problem.scenarios.size()
          << " scenario(s); a, phi_model, saturation and sample_time of " << first.label;
  out.stream() << controller_file_yaml(file, comment.str());
  out.commit();
  for (std::size_t i = 1; i < problem.scenarios.size(); ++i) {
    Scenario other = problem.scenarios[i].scenario;
    other.controller.kind = winner->kind;
    if (winner->found) other.controller.gains = winner->best_gains[i];
    const ControllerFile o{cascade_config(other), other.simulation.sample_time_s};
    if (controller_file_yaml(o) != controller_file_yaml(file))
      std::cerr << "formtune: note: " << path << " holds the controller as on " << first.label
                << "; on " << problem.scenarios[i].label
                << " it differs (gains, a, phi_model, saturation or sample time)\n";
  }
}

}  // namespace

void add_tune_command(CLI::App& app, CommandList& commands) {
  struct Options {
    std::string tuning_file;
    bool json = false;
    std::string history;
    int threads = 0;
    int max_evaluations = 0;
    std::string report;
    std::string resume;
    std::string out;
    bool overwrite = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "tune", "Tune the gains of one cascade, or rank several at their best gains (NLopt)");
  sub->add_option("TUNING", opt->tuning_file, "tuning file (YAML, see docs/tuning.md)")->required();
  sub->add_flag("--json", opt->json, "print one JSON object instead of tables");
  sub->add_option("--history", opt->history,
                  "history CSV, one row per evaluation (default: TUNING's directory, "
                  "<stem>.history.csv)");
  sub->add_option("--threads", opt->threads, "replace optimizer.threads")
      ->check(whole_number_at_least(1));
  sub->add_option("--max-evaluations", opt->max_evaluations, "replace optimizer.max_evaluations")
      ->check(whole_number_at_least(1));
  sub->add_option("--report", opt->report,
                  "also write DIR/report.md with figures (convergence, error curves, ranking)");

  sub->add_option("--resume", opt->resume,
                  "reuse the evaluations of this history (a killed run) and continue it; "
                  "the history is then also the output unless --history is given");
  sub->add_flag("--overwrite", opt->overwrite,
                "replace the history if it exists (without it, or --resume of that file, an "
                "existing history is refused)");

  sub->add_option("--out", opt->out,
                  "write the winning cascade (best tuned cost) as a controller file that "
                  "scenarios, simulate --controller-file and the library load");

  commands.push_back(
      {sub, [opt]() -> int {
         tuning::TuningProblem problem = load_tuning_file(opt->tuning_file);
         for (const auto& ws : problem.scenarios)
           for (const std::string& w : ws.scenario.plausibility_warnings())
             std::cerr << "formtune: warning: " << ws.label << ": " << w << "\n";
         for (const auto& ws : problem.scenarios)
           if (ws.scenario.robot.unapplied_file_delay_s > 0.0)
             std::cerr << "formtune: warning: " << ws.label
                       << ": robot.phi's robot file has a dead time of "
                       << ws.scenario.robot.unapplied_file_delay_s
                       << " s; the continuous mode has none, so it is not applied\n";
         if (opt->threads > 0) problem.optimizer.threads = opt->threads;
         if (opt->max_evaluations > 0) problem.optimizer.max_evaluations = opt->max_evaluations;
         // Under mpirun: rank 0 tunes, every rank simulates a share of each
         // evaluation (tuning/gains/distributed.hpp, docs/cluster.md).
         tuning::DistributedSession mpi;
         if (mpi.rank() > 0) {
           tuning::serve_evaluations(problem);
           return 0;
         }

         std::optional<tuning::ResumeHistory> resumed;  // --resume (docs/cluster.md)
         if (!opt->resume.empty()) resumed = tuning::load_resume_history(opt->resume, problem);
         const std::string history_path = !opt->history.empty() ? opt->history
                                          : !opt->resume.empty()
                                              ? opt->resume
                                              : default_history_path(opt->tuning_file);
         // No output may be a file the tuning file read (its scenarios, their
         // robot and controller files) or another output, and the report
         // directory, which the report replaces whole, may hold none of them.
         // Resumed in place, the history is both input and output, by design.
         ReportRunFiles files;
         files.input(opt->tuning_file, "tuning file");
         files.inputs(problem.input_files, "input file (read for the tuning file)");
         if (!opt->resume.empty() && !io::same_file(opt->resume, history_path))
           files.input(opt->resume, "resumed history");
         files.output(history_path, "history", opt->history.empty() ? "" : "--history");
         files.output(opt->out, "controller file", "--out");
         files.report_directory(opt->report, "--report");
         files.check();
         // A rerun must not replace the rows of an earlier one unasked: the
         // history is refused unless this run continues it (--resume of that
         // file) or --overwrite says to replace it.
         const bool continues = !opt->resume.empty() && io::same_file(opt->resume, history_path);
         if (!opt->overwrite && !continues && io::path_exists(history_path)) {
           // A run still writing it is refused as such (the lock's message).
           { const io::FileLock not_in_use(history_path); }
           throw InputError(history_path + ": the history exists; pass --resume " + history_path +
                            " to continue it or --overwrite to replace it");
         }
         std::optional<ReportDirectory> report;
         if (!opt->report.empty()) report.emplace(opt->report, "--report");
         // --out: refused now if it cannot be written, not after the tuning.
         std::unique_ptr<io::AtomicFile> out_file;
         if (!opt->out.empty())
           out_file = std::make_unique<io::AtomicFile>(opt->out, "controller file");
         // history.hpp: locked; the old file stays whole until a new row is complete.
         tuning::HistoryLog history(history_path, tuning::tuning_history_format(problem),
                                    tuning::problem_fingerprint(problem));
         std::vector<HistoryPoint> points;  // for --report
         Progress progress(static_cast<int>(problem.cascades.size()));

         tuning::TuneOptions options;
         options.stop = &interrupt_flag();
         options.resume = resumed ? &*resumed : nullptr;
         options.on_evaluation = [&](const tuning::EvaluationRecord& rec) {
           const std::string row = tuning::tuning_history_row(problem, rec);
           if (rec.replayed)
             history.append_replayed(row);
           else
             history.append(row);
           points.push_back(history_point(rec));
           progress.update(rec);
         };
         std::vector<tuning::TuningResult> results;
         try {
           const InterruptGuard interrupt;
           results = tuning::tune(problem, options);
           // Resumed into another file: it gets the replayed rows even when
           // nothing new was evaluated; resumed in place, the old file stays.
           history.finish(!opt->resume.empty() && !io::same_file(opt->resume, history_path));
         } catch (...) {
           progress.clear();
           throw;
         }
         progress.clear();
         // The history named in the outputs is the one on disk: a run that added
         // nothing (interrupted at once) leaves the old one, or none.
         const bool history_exists = history.published() || io::path_exists(history_path);
         const std::string shown_history = history_exists ? history_path : std::string();

         if (opt->json)
           std::cout << tuning_json(problem, results, shown_history).dump(2) << "\n";
         else
           write_tuning_report(std::cout, opt->tuning_file, problem, results, shown_history);
         std::cout.flush();
         if (report) {
           // Ctrl-C while the report is written: abandoned, DIR as it was.
           const InterruptGuard interrupt;
           report->stop_on(&interrupt_flag());
           try {
             write_tuning_report_directory(*report, opt->tuning_file, problem, results, points,
                                           shown_history);
           } catch (const ReportInterrupted& e) {
             std::cerr << "formtune: " << io::one_line(e.what()) << "\n";
             return 130;
           }
         }

         if (out_file) write_winner(*out_file, opt->tuning_file, problem, results);

         bool interrupted = false;
         const tuning::TuningResult* failed = nullptr;
         for (const auto& r : results) {
           interrupted = interrupted || r.status == tuning::TuningStatus::kInterrupted;
           if (!failed && r.status == tuning::TuningStatus::kFailed) failed = &r;
         }
         if (interrupted) {
           std::cerr << "formtune: interrupted; the best gains so far are reported\n";
           return 130;
         }
         if (failed) {
           // The cascade, and why its first evaluation (the initial gains) failed.
           const tuning::Evaluation& first = failed->initial;
           std::string why = first.ok()
                                 ? std::string()
                                 : std::string(status_name(first.status)) + ": " + first.message;
           if (why.empty()) why = "no finite cost";
           std::cerr << "formtune: run failed: " << failed->controller
                     << ": every evaluation failed; the first (the "
                     << "initial gains): " << io::one_line(why, 240) << " (see " << history_path
                     << ")\n";
           return 1;
         }
         return 0;
       }});
}

}  // namespace formtune::cli
