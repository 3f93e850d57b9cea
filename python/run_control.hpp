// Running library code from Python: the GIL released, so that other Python
// threads run meanwhile, and Ctrl-C turned into the library's stop flag.
//
// While a run holds the main thread, SIGINT raises the library's stop flag
// (SigintGuard). simulate() then lets Python's handler raise
// KeyboardInterrupt (deliver_sigint); tune() and identify() return the best
// so far, marked interrupted (as the program does, with exit status 130).
#pragma once

#include <pybind11/pybind11.h>

#include <atomic>
#include <csignal>
#include <exception>

namespace formtune::python {

/// What happened to a run besides its result.
struct RunControl {
  std::atomic<bool> stop{false};
  std::atomic<bool> signal_seen{false};
  /// An exception raised by a Python callback; the run was stopped and the
  /// exception is raised again in the caller.
  std::exception_ptr callback_error;
};

/// While a run holds the calling (main) thread, SIGINT raises the library's
/// stop flag instead of Python's "signal tripped" flag, which nothing would
/// look at until the run returns. Installed only on the main thread and when
/// Python handles SIGINT (not ignored, not the default action); the previous
/// handler is restored afterwards (so nested runs, e.g. a simulate() in a
/// tune() callback, restore each other's).
class SigintGuard {
 public:
  explicit SigintGuard(RunControl& control);
  ~SigintGuard();
  SigintGuard(const SigintGuard&) = delete;
  SigintGuard& operator=(const SigintGuard&) = delete;

 private:
  bool installed_ = false;
  struct sigaction previous_ {};
  RunControl* previous_control_ = nullptr;
};

/// Runs `work()` on the calling thread with the GIL released and Ctrl-C
/// turned into control.stop. A callback's exception is rethrown here.
template <class Work>
auto run_released(RunControl& control, Work&& work) -> decltype(work()) {
  auto result = [&] {
    SigintGuard guard(control);
    pybind11::gil_scoped_release release;
    return work();
  }();
  if (control.callback_error) std::rethrow_exception(control.callback_error);
  return result;
}

/// After a run stopped by Ctrl-C: Python's SIGINT handler runs now (by
/// default it raises KeyboardInterrupt, thrown here as error_already_set).
void deliver_sigint();

}  // namespace formtune::python
