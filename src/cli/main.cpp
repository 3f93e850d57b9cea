// formtune — the one program (docs/formats.md §8). Exit status: 0 done; 1 the run failed
// numerically (time and reason on stderr); 2 bad input or usage.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

#include "cli/command.hpp"
#include "formtune/formats/atomic_file.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/version.hpp"

int main(int argc, char** argv) {
  using namespace formtune;
  CLI::App app{
      "formtune — simulate, tune, identify and profile cascaded formation controllers for "
      "three unicycle robots (Camino et al. 2024)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "formtune " FORMTUNE_VERSION);

  cli::CommandList commands;
  cli::add_simulate_command(app, commands);
  cli::add_reproduce_command(app, commands);
  cli::add_identify_command(app, commands);
  cli::add_excite_command(app, commands);
  cli::add_tune_command(app, commands);
  cli::add_gradient_command(app, commands);
  cli::add_sweep_command(app, commands);
  cli::add_log_command(app, commands);
  // Further subcommands add themselves here (see cli/command.hpp).

  std::string names;
  bool known = false;
  for (const auto& command : commands) {
    names += (names.empty() ? "" : ", ") + command.app->get_name();
    known = known || (argc > 1 && command.app->get_name() == argv[1]);
  }
  if (argc > 1 && argv[1][0] != '-' && !known) {
    std::cerr << "formtune: unknown command '" << io::one_line(argv[1], 60)
              << "' (expected one of: " << names << "; see formtune --help)\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // Usage errors are status 2 and one line (CLI11's own codes are not ours).
    std::cerr << "formtune: " << io::one_line(e.what()) << " (see formtune --help)\n";
    return 2;
  }

  try {
    for (auto& command : commands)
      if (command.app->parsed()) return command.run();
  } catch (const InputError& e) {
    // One bounded line without control bytes, whatever the input held.
    std::cerr << "formtune: " << io::one_line(e.what()) << "\n";
    return 2;
  } catch (const RunFailure& e) {
    std::cerr << "formtune: run failed: " << io::one_line(e.what()) << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "formtune: run failed: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "formtune: internal error: " << io::one_line(e.what()) << "\n";
    return 1;
  }
  return 2;
}
