#include "cli/interrupt.hpp"

namespace formtune::cli {
namespace {

std::atomic<bool> g_interrupt_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the SIGINT handler needs a lock-free flag");

extern "C" void on_sigint(int) { g_interrupt_requested.store(true); }

}  // namespace

std::atomic<bool>& interrupt_flag() { return g_interrupt_requested; }

InterruptGuard::InterruptGuard() {
  g_interrupt_requested.store(false);
  struct sigaction action {};
  action.sa_handler = on_sigint;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // a second Ctrl-C ends the program
  sigaction(SIGINT, &action, &previous_);
}

InterruptGuard::~InterruptGuard() { sigaction(SIGINT, &previous_, nullptr); }

}  // namespace formtune::cli
