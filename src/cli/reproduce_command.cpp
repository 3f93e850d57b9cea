// formtune reproduce [--out DIR] [--json]: the paper's Tables 1 and 2, and
// with --out a report with figures (src/reports/reproduce_report.hpp),
// replacing DIR whole or leaving it as it was (docs/formats.md §8.2).
#include <atomic>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include "cli/command.hpp"
#include "cli/interrupt.hpp"
#include "formtune/formats/result_output.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/reports/report_directory.hpp"
#include "formtune/reports/reproduce_report.hpp"
#include "formtune/formats/scenario_yaml.hpp"

namespace formtune::cli {

void add_reproduce_command(CLI::App& app, CommandList& commands) {
  struct Options {
    std::string out_dir;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "reproduce", "Run all six cascades on paper-exp1 and paper-exp2 (the paper's Tables 1-2)");
  sub->add_option(
      "--out", opt->out_dir,
      "write a report to DIR: report.md, tables.md, results.json, figures/ (SVG, PNG), traces/");
  sub->add_flag("--json", opt->json, "print one JSON object instead of tables");

  commands.push_back(
      {sub, [opt]() -> int {
         // The report replaces DIR whole: refused now if it may not.
         std::optional<ReportDirectory> report;
         if (!opt->out_dir.empty()) report.emplace(opt->out_dir, "--out");
         std::vector<std::pair<std::string, Scenario>> experiments;
         for (const auto& e : paper_experiments())
           experiments.emplace_back(e.preset, load_scenario(e.preset));
         SimulateOptions options;
         options.record_trace = !opt->out_dir.empty();
         const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
         // Ctrl-C stops every simulation at once (exit 130, nothing written).
         options.stop = &interrupt_flag();
         std::vector<ExperimentRun> runs;
         {
           const InterruptGuard interrupt;
           runs = run_study(experiments, options, threads);
         }
         if (interrupt_flag().load()) {
           std::cerr << "formtune: interrupted; nothing was written\n";
           return 130;
         }

         for (const auto& run : runs)
           if (!run.result.ok())
             throw RunFailure(run.experiment + " " + run.controller + ": " + run.result.message);
         if (report) {
           // Ctrl-C while the report is written: abandoned, DIR as it was.
           const InterruptGuard interrupt;
           report->stop_on(&interrupt_flag());
           try {
             write_reproduce_report(runs, *report);
           } catch (const ReportInterrupted& e) {
             std::cerr << "formtune: " << io::one_line(e.what()) << "\n";
             return 130;
           }
         }
         if (opt->json) {
           std::cout << study_json(runs).dump(2) << "\n";
         } else {
           for (const auto& e : paper_experiments()) write_ise_table(std::cout, e, runs, false);
           std::cout << setup_note();
           if (!opt->out_dir.empty())
             std::cout << "\nwrote " << opt->out_dir
                       << "/report.md (tables, findings, figures), tables.md, "
                       << "results.json, figures/ and traces/\n";
         }
         return 0;
       }});
}

}  // namespace formtune::cli
