#pragma once

/// @file
/// Parallel map over an index range with ordered completion, progress and cancellation.

#include <cstddef>
#include <functional>

#include "odilab/core/cancellation.hpp"
#include "odilab/core/progress.hpp"

namespace odilab::core {

/// Options of parallel_for_chunks().
struct ParallelOptions {
  unsigned threads = 0;             ///< worker threads; 0: std::thread::hardware_concurrency()
  std::size_t chunk = 1024;         ///< indices per unit of work (>= 1)
  ProgressBar* progress = nullptr;  ///< advanced by each finished chunk, if given
  const CancellationToken* cancel = nullptr;  ///< polled before each chunk, if given
};

/// Runs `work(begin, end)` on the chunks of [0, n) from several threads, and
/// `in_order(begin, end)` on the calling thread for each finished chunk in increasing index
/// order (so results can be streamed to a file in a stable order whatever the thread count).
///
/// Returns the number of indices completed and passed to `in_order` (a prefix [0, k)): n,
/// or less if cancelled. An exception thrown by `work` or `in_order` stops the other
/// workers and is rethrown here.
std::size_t parallel_for_chunks(std::size_t n,
                                const std::function<void(std::size_t, std::size_t)>& work,
                                const std::function<void(std::size_t, std::size_t)>& in_order,
                                const ParallelOptions& options = {});

/// Number of threads `threads` resolves to (0 means all hardware threads, at least 1).
unsigned resolve_thread_count(unsigned threads);

}  // namespace odilab::core
