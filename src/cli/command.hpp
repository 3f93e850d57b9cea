// How the formtune program is put together: each subcommand lives in its own
// file and adds itself to the CLI11 application. The run callback returns the
// exit status; it may throw InputError (exit 2) or RunFailure (exit 1), which
// main() turns into one line on stderr.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

namespace formtune::cli {

struct Command {
  CLI::App* app = nullptr;   ///< the subcommand
  std::function<int()> run;  ///< runs it once parsed; returns the exit status
};

using CommandList = std::vector<Command>;

// One function per subcommand, each in src/cli/<name>_command.cpp.
void add_simulate_command(CLI::App& app, CommandList& commands);
void add_reproduce_command(CLI::App& app, CommandList& commands);
void add_tune_command(CLI::App& app, CommandList& commands);
void add_identify_command(CLI::App& app, CommandList& commands);
void add_excite_command(CLI::App& app, CommandList& commands);
void add_sweep_command(CLI::App& app, CommandList& commands);
void add_log_command(CLI::App& app, CommandList& commands);
void add_gradient_command(CLI::App& app, CommandList& commands);

}  // namespace formtune::cli
