// formtune simulate SCENARIO [--controller NAME] [--controller-file FILE] [--json] [--trace FILE.csv]
#include <fstream>
#include <iostream>
#include <memory>

#include "cli/command.hpp"
#include "formtune/simulation/result_output.hpp"
#include "formtune/simulation/scenario_yaml.hpp"
#include "formtune/models/errors.hpp"

namespace formtune::cli {

void add_simulate_command(CLI::App& app, CommandList& commands) {
  struct Options {
    std::string scenario;
    std::optional<std::string> controller;
    std::optional<std::string> controller_file;
    bool json = false;
    std::string trace_path;
    double trace_interval_s = 0.1;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Simulate one scenario (a YAML file or a preset: paper-exp1, paper-exp2)");
  sub->add_option("SCENARIO", opt->scenario, "scenario file or preset name")->required();
  sub->add_option("--controller", opt->controller,
                  "replace controller.name: pd, pd-di, pd-smcv, smc, smc-smcv, smc-di");
  sub->add_option("--controller-file", opt->controller_file,
                  "use the controller of this file (formtune tune --out) instead of the "
                  "scenario's, as controller: {from: FILE} would");
  sub->add_flag("--json", opt->json, "print one JSON object instead of tables");
  sub->add_option("--trace", opt->trace_path,
                  "write the time series (t, q, q_d, robot states, U_c, U_ref) as CSV");
  sub->add_option("--trace-interval", opt->trace_interval_s,
                  "trace spacing in continuous mode [s] (sampled mode traces every sample)")
      ->check(CLI::PositiveNumber);

  commands.push_back({sub, [opt]() -> int {
    ScenarioOverrides overrides;
    overrides.controller_name = opt->controller;
    overrides.controller_file = opt->controller_file;
    const Scenario scenario = load_scenario(opt->scenario, overrides);
    SimulateOptions options;
    options.record_trace = !opt->trace_path.empty();
    options.trace_interval_s = opt->trace_interval_s;
    std::ofstream trace_file;
    if (options.record_trace) {
      trace_file.open(opt->trace_path);
      if (!trace_file) throw InputError(opt->trace_path + ": cannot write the trace file");
    }
    const SimulationResult result = simulate(scenario, options);
    if (options.record_trace) write_trace_csv(trace_file, result);
    if (!result.ok()) throw RunFailure(result.controller + ": " + result.message);
    if (opt->json)
      std::cout << simulation_json(result).dump(2) << "\n";
    else
      write_simulation_table(std::cout, scenario_label(opt->scenario), result);
    return 0;
  }});
}

}  // namespace formtune::cli
