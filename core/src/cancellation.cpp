#include "odilab/core/cancellation.hpp"

#include <csignal>

namespace odilab::core {
namespace {

CancellationToken g_interrupt;

extern "C" void on_interrupt(int signal_number) {
  g_interrupt.request();
  // Restore the default so that a second Ctrl-C ends the process immediately.
  std::signal(signal_number, SIG_DFL);
}

}  // namespace

static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

CancellationToken& interrupt_token() noexcept {
  return g_interrupt;
}

void install_interrupt_handler() {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
}

}  // namespace odilab::core
