// The one way tests run programs (the formtune program, mpirun): exit
// status, stdout and stderr. A program killed by a signal reports 128 + the
// signal, as a shell does (139 for SIGSEGV), so a crash never passes for an
// exit status a test expects.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace formtune::testing {

struct ProgramRun {
  int exit_status = -1;
  std::string out;
  std::string err;
};

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The default directory for a run's captured output.
inline std::filesystem::path default_run_dir() {
  return std::filesystem::temp_directory_path() / ("formtune-cli-" + std::to_string(::getpid()));
}

/// Runs a shell command line (already quoted; it may redirect its own
/// output) with stdin from /dev/null and stdout, stderr captured in
/// DIR/out.txt and DIR/err.txt.
inline ProgramRun run_command(const std::string& command_line,
                              const std::filesystem::path& dir = default_run_dir()) {
  std::filesystem::create_directories(dir);
  const auto out = dir / "out.txt", err = dir / "err.txt";
  const std::string cmd =
      "{ " + command_line + "\n} >'" + out.string() + "' 2>'" + err.string() + "' </dev/null";
  const int raw = std::system(cmd.c_str());
  ProgramRun r;
  if (WIFEXITED(raw)) {
    r.exit_status = WEXITSTATUS(raw);
  } else if (WIFSIGNALED(raw)) {
    r.exit_status = 128 + WTERMSIG(raw);
  }
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

/// Runs `formtune ARGS` (ARGS already shell-quoted).
inline ProgramRun run_formtune(const std::string& args,
                               const std::filesystem::path& dir = default_run_dir()) {
  return run_command(std::string("'") + FORMTUNE_PROGRAM + "' " + args, dir);
}

inline std::filesystem::path write_temp_file(const std::string& name, const std::string& text) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("formtune-files-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

}  // namespace formtune::testing
