#pragma once

/// @file
/// Cooperative cancellation of long jobs (Ctrl-C).

#include <atomic>

namespace odilab::core {

/// A flag that long jobs poll between units of work.
class CancellationToken {
 public:
  void request() noexcept { requested_.store(true, std::memory_order_relaxed); }
  bool requested() const noexcept { return requested_.load(std::memory_order_relaxed); }
  void reset() noexcept { requested_.store(false, std::memory_order_relaxed); }

 private:
  std::atomic<bool> requested_{false};
};

/// The process-wide token set by SIGINT and SIGTERM once install_interrupt_handler() ran.
CancellationToken& interrupt_token() noexcept;

/// Installs handlers so that the first SIGINT/SIGTERM requests interrupt_token(); a second
/// one terminates the process at once (default action).
void install_interrupt_handler();

}  // namespace odilab::core
