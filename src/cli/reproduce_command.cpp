// formtune reproduce [--out DIR] [--json]: the paper's Tables 1 and 2.
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "cli/command.hpp"
#include "io/result_output.hpp"
#include "io/scenario_yaml.hpp"
#include "models/errors.hpp"
#include "simulation/reproduce.hpp"

namespace formtune::cli {

namespace {

const std::vector<std::pair<std::string, std::string>> kExperiments = {
    {"paper-exp1", "Table 1: ISE without disturbance (paper-exp1, 50 s)"},
    {"paper-exp2", "Table 2: ISE with the disturbance k = 15 from t = 50 s (paper-exp2, 100 s)"}};

/// One table laid out like the paper's: rows the controllers, columns the
/// ISE of d1 d2 beta xc yc theta; each cell "ours (paper)".
void write_table(std::ostream& out, const std::string& experiment, const std::string& title,
                 const std::vector<ExperimentRun>& runs, bool markdown) {
  out << (markdown ? "### " : "") << title << "\n\n";
  if (markdown) {
    out << "| controller |";
    for (const char* n : kFormationNames) out << " " << n << " |";
    out << "\n|---|";
    for (int k = 0; k < 6; ++k) out << "---:|";
    out << "\n";
  } else {
    out << std::left << std::setw(10) << "controller";
    for (const char* n : kFormationNames) out << std::right << std::setw(20) << n;
    out << "\n";
  }
  for (const auto& run : runs) {
    if (run.experiment != experiment) continue;
    const auto paper = paper_ise(experiment, run.controller);
    if (markdown) out << "| " << run.controller << " |";
    else out << std::left << std::setw(10) << run.controller;
    for (int k = 0; k < 6; ++k) {
      std::string cell = run.result.ok() ? format_number(run.result.metrics.ise(k)) : "failed";
      cell += paper ? " (" + format_number((*paper)(k)) + ")" : " (–)";
      if (markdown) out << " " << cell << " |";
      else out << std::right << std::setw(20) << cell;
    }
    out << "\n";
  }
  out << "\n";
}

void write_notes(std::ostream& out) {
  out << "Each cell: our ISE (the paper's printed value). smc-di is the combination the paper\n"
         "left out. Our set-up differs from the paper's where the paper is silent (a = 0.2 m,\n"
         "the triangle d1 = d2 = 2 m, beta = pi/3, theta tangent, the initial poses, the\n"
         "switch width, exp2's 100 s; see models/presets/), so the numbers are not expected\n"
         "to match the paper's; compare the rankings.\n";
}

}  // namespace

void add_reproduce_command(CLI::App& app, CommandList& commands) {
  struct Options {
    std::string out_dir;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "reproduce", "Run all six cascades on paper-exp1 and paper-exp2 (the paper's Tables 1-2)");
  sub->add_option("--out", opt->out_dir,
                  "write the tables (Markdown), the JSON and every run's trace CSV to DIR");
  sub->add_flag("--json", opt->json, "print one JSON object instead of tables");

  commands.push_back({sub, [opt]() -> int {
    std::vector<std::pair<std::string, Scenario>> experiments;
    for (const auto& [name, title] : kExperiments) experiments.emplace_back(name, load_scenario(name));
    SimulateOptions options;
    options.record_trace = !opt->out_dir.empty();
    const int threads = std::max(1u, std::thread::hardware_concurrency());
    const std::vector<ExperimentRun> runs = run_study(experiments, options, threads);

    nlohmann::json json = {{"experiments", nlohmann::json::object()}};
    for (const auto& run : runs) {
      nlohmann::json entry = {{"ise", per_variable_json(run.result.metrics.ise)},
                              {"status", status_name(run.result.status)}};
      if (!run.result.ok()) entry["message"] = run.result.message;
      if (const auto paper = paper_ise(run.experiment, run.controller))
        entry["paper_ise"] = per_variable_json(*paper);
      json["experiments"][run.experiment][run.controller] = entry;
    }

    if (!opt->out_dir.empty()) {
      namespace fs = std::filesystem;
      std::error_code ec;
      fs::create_directories(opt->out_dir, ec);
      if (ec) throw InputError(opt->out_dir + ": cannot create the directory (" + ec.message() + ")");
      std::ofstream md(fs::path(opt->out_dir) / "tables.md");
      md << "# formtune reproduce: Camino et al. 2024, Tables 1 and 2\n\n";
      for (const auto& [name, title] : kExperiments) write_table(md, name, title, runs, true);
      write_notes(md);
      std::ofstream(fs::path(opt->out_dir) / "results.json") << json.dump(2) << "\n";
      for (const auto& run : runs) {
        std::ofstream csv(fs::path(opt->out_dir) / (run.experiment + "-" + run.controller + ".csv"));
        write_trace_csv(csv, run.result);
      }
    }

    if (opt->json) {
      std::cout << json.dump(2) << "\n";
    } else {
      for (const auto& [name, title] : kExperiments) write_table(std::cout, name, title, runs, false);
      write_notes(std::cout);
      if (!opt->out_dir.empty()) std::cout << "\nwrote " << opt->out_dir << "/tables.md, results.json and traces\n";
    }
    for (const auto& run : runs)
      if (!run.result.ok()) {
        std::cerr << "formtune: " << run.experiment << " " << run.controller << ": "
                  << run.result.message << "\n";
        return 1;
      }
    return 0;
  }});
}

}  // namespace formtune::cli
