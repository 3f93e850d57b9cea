// formtune simulate SCENARIO [--controller NAME[,NAME…] | all] [--controller-file FILE] [--json]
//                            [--trace FILE.csv] [--trace-interval S] [--report DIR]
//
// Ctrl-C stops the simulation at once (exit 130, nothing written; with --json
// the object of an interrupted run on stdout). Ctrl-C while the report is
// written abandons it: DIR is left as it was (docs/formats.md §8.2).
#include <atomic>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "cli/command.hpp"
#include "cli/interrupt.hpp"
#include "cli/option_checks.hpp"
#include "formtune/formats/atomic_file.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/formats/result_output.hpp"
#include "formtune/reports/simulation_table.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/reports/report_directory.hpp"
#include "formtune/reports/simulate_report.hpp"

namespace formtune::cli {

void add_simulate_command(CLI::App& app, CommandList& commands) {
  struct Options {
    std::string scenario;
    std::vector<std::string> controllers;
    std::optional<std::string> controller_file;
    bool json = false;
    std::string trace_path;
    double trace_interval_s = 0.1;
    std::string report_dir;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Simulate one scenario (a YAML file or a preset: paper-exp1, paper-exp2)");
  sub->add_option("SCENARIO", opt->scenario, "scenario file or preset name")->required();
  sub->add_option("--controller", opt->controllers,
                  "replace controller.name: pd, pd-di, pd-smcv, smc, smc-smcv, smc-di; several "
                  "(comma separated) or all run one after the other");
  sub->add_option("--controller-file", opt->controller_file,
                  "use the controller of this file (formtune tune --out) instead of the "
                  "scenario's, as controller: {from: FILE} would");
  sub->add_flag("--json", opt->json,
                "print one JSON object instead of tables (also when the run fails)");
  sub->add_option(
      "--trace", opt->trace_path,
      "write the time series (t, q, q_d, robot states, U_c, U_ref) as CSV (one cascade)");
  CLI::Option* interval =
      sub->add_option(
             "--trace-interval", opt->trace_interval_s,
             "trace spacing in continuous mode [s] (default 0.1; sampled mode traces one row "
             "per sample and warns); at most " +
                 std::to_string(static_cast<long>(kMaxTraceRows)) + " rows")
          ->check(number_above(0.0));
  sub->add_option("--report", opt->report_dir,
                  "write a report to DIR: report.md (ISE table), results.json, figures/ (errors, "
                  "centroid path, commands; SVG and PNG), traces/");

  commands.push_back(
      {sub, [opt, interval]() -> int {
         if (!std::isfinite(opt->trace_interval_s) || !(opt->trace_interval_s > 0.0))
           throw InputError("--trace-interval: expected a finite number > 0");
         if (!opt->controllers.empty() && opt->controller_file)
           throw InputError(
               "--controller and --controller-file: give one (the file holds the cascade and its "
               "gains)");
         std::vector<std::optional<std::string>> names;
         for (const std::string& n : split_list("--controller", opt->controllers)) {
           if (n == "all")
             for (const auto c : kCascadeNames) names.emplace_back(std::string(c));
           else
             names.emplace_back(n);
         }
         if (names.empty()) names.emplace_back(std::nullopt);  // the scenario's own controller
         std::vector<Scenario> scenarios;
         const io::InputRecorder read;  // the scenario and the robot, controller files it names
         for (const auto& n : names) {
           ScenarioOverrides overrides;
           overrides.controller_name = n;
           overrides.controller_file = opt->controller_file;
           scenarios.push_back(load_scenario(opt->scenario, overrides));
         }
         if (scenarios.size() > 1 && !opt->trace_path.empty())
           throw InputError(
               "--trace: writes the time series of one cascade; with several, use --report DIR "
               "(its traces/ holds one CSV per cascade)");

         const Scenario& scenario = scenarios.front();
         const bool sampled = scenario.simulation.sample_time_s.has_value();
         SimulateOptions options;
         options.record_trace = !opt->trace_path.empty() || !opt->report_dir.empty();
         options.trace_interval_s = opt->trace_interval_s;
         // Sampled mode has no trace spacing to choose: said, not silently ignored.
         if (interval->count() > 0 && sampled)
           std::cerr << "formtune: warning: --trace-interval is ignored in sampled mode: the trace "
                        "has one row "
                        "per sample (Ts = "
                     << format_number(*scenario.simulation.sample_time_s, 6)
                     << " s) and one at the end\n";
         else if (interval->count() > 0 && !options.record_trace)
           std::cerr
               << "formtune: warning: --trace-interval has no effect without --trace or --report\n";
         for (const std::string& w : scenario.plausibility_warnings())
           std::cerr << "formtune: warning: " << w << "\n";
         if (scenario.robot.unapplied_file_delay_s > 0.0)
           std::cerr << "formtune: warning: robot.phi's robot file has a dead time of "
                     << format_number(scenario.robot.unapplied_file_delay_s, 6)
                     << " s; the continuous mode has none, so it is not applied (give "
                        "simulation.sample_time to apply it)\n";
         if (options.record_trace) {
           if (const std::string why = trace_size_problem(scenario, options); !why.empty())
             throw InputError("--trace-interval: " + why);
         }
         // No output may be an input or another output, and the report
         // directory, which the report replaces whole, may hold neither.
         ReportRunFiles files;
         if (io::path_exists(opt->scenario))
           files.input(opt->scenario, "scenario file");  // not a preset
         files.inputs(read.paths(), "input file (read for the scenario)");
         files.output(opt->trace_path, "trace file", "--trace");
         files.report_directory(opt->report_dir, "--report");
         files.check();
         std::optional<ReportDirectory> report;
         if (!opt->report_dir.empty()) report.emplace(opt->report_dir, "--report");
         // The temporary is created up front: a path that cannot be written is
         // refused before the simulation, and a failed run replaces nothing.
         std::unique_ptr<io::AtomicFile> trace_file;
         if (!opt->trace_path.empty())
           trace_file = std::make_unique<io::AtomicFile>(opt->trace_path, "trace file");

         options.stop = &interrupt_flag();
         std::vector<SimulationResult> results;
         {
           const InterruptGuard interrupt;
           for (const Scenario& s : scenarios) {
             results.push_back(simulate(s, options));
             if (results.back().status == SimulationStatus::kInterrupted) break;
           }
         }
         if (results.back().status == SimulationStatus::kInterrupted) {
           // --json still prints one object, as for a failed run (docs/formats.md §8).
           if (opt->json)
             std::cout << simulation_failure_json(results.back()).dump(2) << "\n" << std::flush;
           std::cerr << "formtune: interrupted at t = " << results.back().failure_time_s
                     << " s; nothing was written\n";
           return 130;
         }
         // The trace of a failed run is written too (it shows how it failed); the
         // exit status says that it failed.
         if (trace_file) {
           write_trace_csv(trace_file->stream(), results.front());
           trace_file->commit();
         }
         const std::string label = scenario_label(opt->scenario);
         if (!opt->report_dir.empty()) {
           std::string command =
               "formtune simulate " + opt->scenario + " --report " + opt->report_dir;
           if (!opt->controllers.empty()) {
             const std::vector<std::string> listed = split_list("--controller", opt->controllers);
             command += " --controller ";
             for (std::size_t i = 0; i < listed.size(); ++i) command += (i ? "," : "") + listed[i];
           }
           if (interval->count() > 0 && !sampled)
             command += " --trace-interval " + format_number(opt->trace_interval_s, 6);
           // Ctrl-C while the report is written: abandoned, DIR as it was.
           const InterruptGuard interrupt;
           report->stop_on(&interrupt_flag());
           try {
             write_simulate_report(opt->scenario, scenario, results, *report, command,
                                   opt->trace_interval_s);
           } catch (const ReportInterrupted& e) {
             std::cerr << "formtune: " << io::one_line(e.what()) << "\n";
             return 130;
           }
         }

         const SimulationResult* failed = nullptr;
         for (const auto& r : results)
           if (!r.ok() && !failed) failed = &r;
         if (results.size() == 1) {
           const SimulationResult& result = results.front();
           if (failed) {
             if (opt->json)
               std::cout << simulation_failure_json(result).dump(2) << "\n" << std::flush;
             throw RunFailure(result.controller + ": " + result.message);
           }
           if (opt->json)
             std::cout << simulation_json(result).dump(2) << "\n";
           else
             write_simulation_table(std::cout, label, result);
         } else if (opt->json) {
           std::cout << simulate_report_json(label, results).dump(2) << "\n";
         } else {
           for (std::size_t i = 0; i < results.size(); ++i) {
             if (i) std::cout << "\n";
             if (results[i].ok())
               write_simulation_table(std::cout, label, results[i]);
             else
               std::cout << "formtune simulate " << label << ": " << results[i].controller
                         << " failed: " << results[i].message << "\n";
           }
         }
         if (!opt->report_dir.empty() && !opt->json)
           std::cout << "\nwrote " << opt->report_dir
                     << "/report.md (ISE table, figures), results.json, figures/ "
                     << "and traces/\n";
         if (failed) throw RunFailure(failed->controller + ": " + failed->message);
         return 0;
       }});
}

}  // namespace formtune::cli
