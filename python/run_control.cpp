// The SIGINT handler of the runs (run_control.hpp).
#include "run_control.hpp"

namespace py = pybind11;

namespace formtune::python {
namespace {

static_assert(std::atomic<bool>::is_always_lock_free, "the SIGINT handler needs lock-free flags");

std::atomic<RunControl*> g_interruptible{nullptr};
static_assert(std::atomic<RunControl*>::is_always_lock_free,
              "the SIGINT handler needs a lock-free pointer");

extern "C" void on_sigint(int) {
  if (RunControl* c = g_interruptible.load()) {
    c->signal_seen.store(true);
    c->stop.store(true);
  }
}

bool on_main_thread() {
  const py::module_ threading = py::module_::import("threading");
  return threading.attr("get_ident")().equal(threading.attr("main_thread")().attr("ident"));
}

}  // namespace

SigintGuard::SigintGuard(RunControl& control) {
  if (!on_main_thread()) return;
  struct sigaction current {};
  sigaction(SIGINT, nullptr, &current);
  if (current.sa_handler == SIG_IGN || current.sa_handler == SIG_DFL) return;
  previous_control_ = g_interruptible.exchange(&control);
  struct sigaction action {};
  action.sa_handler = on_sigint;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previous_);
  installed_ = true;
}

SigintGuard::~SigintGuard() {
  if (!installed_) return;
  sigaction(SIGINT, &previous_, nullptr);
  g_interruptible.store(previous_control_);
}

void deliver_sigint() {
  PyErr_SetInterrupt();
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

}  // namespace formtune::python
