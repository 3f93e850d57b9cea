// Ctrl-C while a command runs (docs/formats.md §8): the first SIGINT sets the
// flag the library's runs poll (SimulateOptions::stop, TuneOptions::stop,
// SweepOptions::stop, IdentificationSettings::stop), so the run ends at its
// next check and keeps what it has; the command then says what it kept (exit
// 130). A second Ctrl-C ends the program at once (the default action is back
// after the first). One guard for every command.
#pragma once

#include <atomic>
#include <csignal>

namespace formtune::cli {

/// The flag the handler sets; cleared by each InterruptGuard.
std::atomic<bool>& interrupt_flag();

/// Installs the handler for its lifetime (clearing the flag) and restores the
/// previous action when it ends, by return or by exception.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  struct sigaction previous_ {};
};

}  // namespace formtune::cli
