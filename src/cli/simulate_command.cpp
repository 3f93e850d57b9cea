// formtune simulate SCENARIO [--controller NAME[,NAME…] | all] [--json] [--trace FILE.csv]
//                            [--trace-interval S] [--report DIR]
#include <fstream>
#include <iostream>
#include <memory>

#include "cli/command.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/simulation/result_output.hpp"
#include "formtune/simulation/scenario_yaml.hpp"
#include "formtune/simulation/simulate_report.hpp"

namespace formtune::cli {

void add_simulate_command(CLI::App& app, CommandList& commands) {
  struct Options {
    std::string scenario;
    std::vector<std::string> controllers;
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
                  "(comma separated) or all run one after the other")
      ->delimiter(',');
  sub->add_flag("--json", opt->json, "print one JSON object instead of tables");
  sub->add_option("--trace", opt->trace_path,
                  "write the time series (t, q, q_d, robot states, U_c, U_ref) as CSV (one cascade)");
  CLI::Option* interval = sub->add_option(
      "--trace-interval", opt->trace_interval_s,
      "trace spacing in continuous mode [s] (default 0.1; sampled mode traces one row per sample)")
                              ->check(CLI::PositiveNumber);
  sub->add_option("--report", opt->report_dir,
                  "write a report to DIR: report.md (ISE table), results.json, figures/ (errors, "
                  "centroid path, commands; SVG and PNG), traces/");

  commands.push_back({sub, [opt, interval]() -> int {
    std::vector<std::optional<std::string>> names;
    for (const std::string& n : opt->controllers) {
      if (n == "all")
        for (const auto c : kCascadeNames) names.emplace_back(std::string(c));
      else
        names.emplace_back(n);
    }
    if (names.empty()) names.emplace_back(std::nullopt);  // the scenario's own controller
    std::vector<Scenario> scenarios;
    for (const auto& n : names) scenarios.push_back(load_scenario(opt->scenario, n));
    if (scenarios.size() > 1 && !opt->trace_path.empty())
      throw InputError("--trace: writes the time series of one cascade; with several, use --report DIR "
                       "(its traces/ holds one CSV per cascade)");

    const bool sampled = scenarios.front().simulation.sample_time_s.has_value();
    const bool traced = !opt->trace_path.empty() || !opt->report_dir.empty();
    if (interval->count() > 0 && sampled)
      std::cerr << "formtune: warning: --trace-interval is ignored in sampled mode: the trace has one row "
                   "per sample (Ts = "
                << format_number(*scenarios.front().simulation.sample_time_s, 6) << " s) and one at the end\n";
    else if (interval->count() > 0 && !traced)
      std::cerr << "formtune: warning: --trace-interval has no effect without --trace or --report\n";

    SimulateOptions options;
    options.record_trace = traced;
    options.trace_interval_s = opt->trace_interval_s;
    std::ofstream trace_file;
    if (!opt->trace_path.empty()) {
      trace_file.open(opt->trace_path);
      if (!trace_file) throw InputError(opt->trace_path + ": cannot write the trace file");
    }
    std::vector<SimulationResult> results;
    for (const Scenario& s : scenarios) results.push_back(simulate(s, options));
    if (!opt->trace_path.empty()) write_trace_csv(trace_file, results.front());

    const std::string label = scenario_label(opt->scenario);
    if (!opt->report_dir.empty()) {
      std::string command = "formtune simulate " + opt->scenario + " --report " + opt->report_dir;
      if (!opt->controllers.empty()) {
        command += " --controller ";
        for (std::size_t i = 0; i < opt->controllers.size(); ++i) command += (i ? "," : "") + opt->controllers[i];
      }
      if (interval->count() > 0 && !sampled) command += " --trace-interval " + format_number(opt->trace_interval_s, 6);
      write_simulate_report(opt->scenario, scenarios.front(), results, opt->report_dir, command,
                            opt->trace_interval_s);
    }
    const SimulationResult* failed = nullptr;
    for (const auto& r : results)
      if (!r.ok() && !failed) failed = &r;
    if (results.size() == 1) {
      // One cascade: nothing is printed for a failed run, only why it failed.
      if (failed) throw RunFailure(failed->controller + ": " + failed->message);
      if (opt->json)
        std::cout << simulation_json(results.front()).dump(2) << "\n";
      else
        write_simulation_table(std::cout, label, results.front());
    } else if (opt->json) {
      std::cout << simulate_report_json(label, results).dump(2) << "\n";
    } else {
      for (std::size_t i = 0; i < results.size(); ++i) {
        if (i) std::cout << "\n";
        if (results[i].ok())
          write_simulation_table(std::cout, label, results[i]);
        else
          std::cout << "formtune simulate " << label << ": " << results[i].controller << " failed: "
                    << results[i].message << "\n";
      }
    }
    if (!opt->report_dir.empty() && !opt->json)
      std::cout << "\nwrote " << opt->report_dir << "/report.md (ISE table, figures), results.json, figures/ "
                << "and traces/\n";
    if (failed) throw RunFailure(failed->controller + ": " + failed->message);
    return 0;
  }});
}

}  // namespace formtune::cli
