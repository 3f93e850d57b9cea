// formtune simulate SCENARIO [--controller NAME] [--json] [--trace FILE.csv]
//
// Ctrl-C stops the simulation at once (exit 130, nothing written).
#include <atomic>
#include <cmath>
#include <csignal>
#include <iostream>
#include <memory>

#include "cli/command.hpp"
#include "formtune/io/atomic_file.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/simulation/result_output.hpp"
#include "formtune/simulation/scenario_yaml.hpp"

namespace formtune::cli {

namespace {
std::atomic<bool> g_simulate_stop{false};
void on_simulate_sigint(int) {
  g_simulate_stop.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the program
}
}  // namespace

void add_simulate_command(CLI::App& app, CommandList& commands) {
  struct Options {
    std::string scenario;
    std::optional<std::string> controller;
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
  sub->add_flag("--json", opt->json, "print one JSON object instead of tables (also when the run fails)");
  sub->add_option("--trace", opt->trace_path,
                  "write the time series (t, q, q_d, robot states, U_c, U_ref) as CSV");
  sub->add_option("--trace-interval", opt->trace_interval_s,
                  "trace spacing in continuous mode [s] (sampled mode traces every sample); "
                  "at most " + std::to_string(static_cast<long>(kMaxTraceRows)) + " rows")
      ->check(CLI::PositiveNumber);

  commands.push_back({sub, [opt]() -> int {
    if (!std::isfinite(opt->trace_interval_s) || !(opt->trace_interval_s > 0.0))
      throw InputError("--trace-interval: expected a finite number > 0");
    const Scenario scenario = load_scenario(opt->scenario, opt->controller);
    SimulateOptions options;
    options.record_trace = !opt->trace_path.empty();
    options.trace_interval_s = opt->trace_interval_s;
    if (options.record_trace) {
      if (const std::string why = trace_size_problem(scenario, options); !why.empty())
        throw InputError("--trace-interval: " + why);
      io::refuse_same_file(opt->trace_path, "trace file", opt->scenario, "scenario file");
    }
    // The temporary is created up front: a path that cannot be written is
    // refused before the simulation, and a failed run replaces nothing.
    std::unique_ptr<io::AtomicFile> trace_file;
    if (options.record_trace) trace_file = std::make_unique<io::AtomicFile>(opt->trace_path, "trace file");

    g_simulate_stop.store(false);
    struct sigaction action {}, previous {};
    action.sa_handler = on_simulate_sigint;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous);
    options.stop = &g_simulate_stop;
    SimulationResult result;
    try {
      result = simulate(scenario, options);
    } catch (...) {
      sigaction(SIGINT, &previous, nullptr);
      throw;
    }
    sigaction(SIGINT, &previous, nullptr);
    if (result.status == SimulationStatus::kInterrupted) {
      std::cerr << "formtune: interrupted at t = " << result.failure_time_s << " s; nothing was written\n";
      return 130;
    }
    if (!result.ok()) {
      // The trace of a failed run is written too (it shows how it failed);
      // the exit status says that it failed.
      if (trace_file) {
        write_trace_csv(trace_file->stream(), result);
        trace_file->commit();
      }
      if (opt->json) std::cout << simulation_failure_json(result).dump(2) << "\n" << std::flush;
      throw RunFailure(result.controller + ": " + result.message);
    }
    if (trace_file) {
      write_trace_csv(trace_file->stream(), result);
      trace_file->commit();
    }
    if (opt->json)
      std::cout << simulation_json(result).dump(2) << "\n";
    else
      write_simulation_table(std::cout, scenario_label(opt->scenario), result);
    return 0;
  }});
}

}  // namespace formtune::cli
