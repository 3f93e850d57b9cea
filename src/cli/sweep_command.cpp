// formtune sweep SWEEP.yaml [--json] [--csv FILE] [--figure STEM] [--threads N]
//                           [--history FILE] [--resume FILE]
//
// Robustness sweeps (docs/cluster.md): each listed cascade over a
// grid or sample of plant perturbations; the per-variable ISE table as CSV
// (default: next to the sweep file, <stem>.sweep.csv) and JSON (--json on
// stdout), a human table otherwise, and optionally a figure of ISE against
// the perturbation. Every finished simulation is appended to the history
// (<stem>.sweep-history.csv) at once; --resume reuses them. Ctrl-C stops at
// once (exit 130) and keeps what was done in the history. Under mpirun the
// cells are spread over the ranks; rank 0 writes every output.
#include <atomic>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "cli/command.hpp"
#include "cli/interrupt.hpp"
#include "cli/option_checks.hpp"
#include "formtune/formats/sweep_history.hpp"
#include "formtune/formats/sweep_output.hpp"
#include "formtune/formats/sweep_yaml.hpp"
#include "formtune/reports/sweep_report.hpp"
#include "formtune/formats/atomic_file.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/tuning/gains/distributed.hpp"

namespace formtune::cli {

namespace {

std::string beside(const std::string& file, const std::string& suffix) {
  const std::filesystem::path p(file);
  return (p.parent_path() / (p.stem().string() + suffix)).string();
}

}  // namespace

void add_sweep_command(CLI::App& app, CommandList& commands) {
  struct Options {
    std::string file;
    bool json = false;
    std::string csv;
    std::string figure;
    std::string history;
    std::string resume;
    int threads = 0;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "sweep", "Simulate cascades over a grid or sample of plant perturbations (ISE table)");
  sub->add_option("SWEEP", opt->file, "sweep file (YAML, see docs/cluster.md)")->required();
  sub->add_flag("--json", opt->json, "print the table as one JSON object instead");
  sub->add_option("--csv", opt->csv,
                  "the ISE table (default: SWEEP's directory, <stem>.sweep.csv)");
  sub->add_option("--figure", opt->figure,
                  "also draw ISE against the perturbation: STEM.svg, STEM.png");
  sub->add_option("--history", opt->history,
                  "one row per finished simulation (default: <stem>.sweep-history.csv)");
  sub->add_option("--resume", opt->resume, "reuse the simulations of this sweep history");
  sub->add_option("--threads", opt->threads, "replace threads")->check(whole_number_at_least(1));

  commands.push_back(
      {sub, [opt]() -> int {
         tuning::SweepProblem problem = load_sweep_file(opt->file);
         if (opt->threads > 0) problem.threads = opt->threads;
         std::optional<tuning::SweepHistory> resumed;
         if (!opt->resume.empty()) resumed = tuning::load_sweep_history(opt->resume, problem);
         // Under mpirun every rank simulates a share; rank 0 writes everything.
         tuning::DistributedSession mpi;
         if (mpi.rank() > 0) {
           tuning::SweepOptions worker;
           worker.known = resumed ? &resumed->cells : nullptr;
           tuning::run_sweep(problem, worker);
           return 0;
         }
         const std::string history_path = !opt->history.empty() ? opt->history
                                          : !opt->resume.empty()
                                              ? opt->resume
                                              : beside(opt->file, ".sweep-history.csv");
         const std::string csv_path = opt->csv.empty() ? beside(opt->file, ".sweep.csv") : opt->csv;
         // No output may be a file the sweep file read (its scenario, the robot
         // and controller files that reads) or another output. Resumed in place,
         // the history is both, by design.
         io::FileRoles files;
         files.input(opt->file, "sweep file");
         files.inputs(problem.input_files, "input file (read for the sweep file)");
         if (!opt->resume.empty() && !io::same_file(opt->resume, history_path))
           files.input(opt->resume, "resumed history");
         files.output(history_path, "history");
         files.output(csv_path, "sweep table");
         if (!opt->figure.empty())
           for (const char* ext : {".dat", ".gp", ".svg", ".png"})
             files.output(opt->figure + ext, "figure");
         files.check();
         // As tune --resume re-simulates evaluation 0: the replayed numbers are
         // checked against a fresh simulation of the first one.
         if (resumed) tuning::verify_sweep_history(problem, *resumed);
         // history.hpp: locked; the old file stays whole until a new row is complete.
         tuning::HistoryLog history(history_path, tuning::sweep_history_format(),
                                    tuning::sweep_fingerprint(problem));
         if (resumed)
           for (const auto& c : resumed->cells)
             if (c) history.append_replayed(tuning::sweep_history_row(*c));

         tuning::SweepOptions options;
         options.stop = &interrupt_flag();
         options.known = resumed ? &resumed->cells : nullptr;
         options.on_cell = [&](const tuning::SweepCell& cell, int, int) {
           history.append(tuning::sweep_history_row(cell));
         };
         tuning::SweepResult result;
         {
           const InterruptGuard interrupt;
           result = tuning::run_sweep(problem, options);
           // Resumed into another file: it gets the replayed rows even when
           // nothing new was evaluated; resumed in place, the old file stays.
           history.finish(!opt->resume.empty() && !io::same_file(opt->resume, history_path));
         }
         if (result.status == tuning::SweepStatus::kInterrupted) {
           std::cerr << "formtune: interrupted; the finished simulations are in " << history_path
                     << " (--resume " << history_path << " continues)\n";
           return 130;
         }
         io::write_file_atomically(csv_path, "sweep table", [&](std::ostream& csv) {
           write_sweep_csv(csv, problem, result);
         });
         if (!opt->figure.empty()) render_figure(sweep_figure(problem, result), opt->figure);
         if (opt->json)
           std::cout << sweep_json(problem, result).dump(2) << "\n";
         else {
           write_sweep_table(std::cout, opt->file, problem, result);
           std::cout << "table           " << csv_path << "\nhistory         " << history_path
                     << "\n";
         }
         return 0;
       }});
}

}  // namespace formtune::cli
