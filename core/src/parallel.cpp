#include "odilab/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace odilab::core {

unsigned resolve_thread_count(unsigned threads) {
  if (threads == 0) {
    threads = std::thread::hardware_concurrency();
  }
  return std::max(1U, threads);
}

std::size_t parallel_for_chunks(std::size_t n,
                                const std::function<void(std::size_t, std::size_t)>& work,
                                const std::function<void(std::size_t, std::size_t)>& in_order,
                                const ParallelOptions& options) {
  if (options.chunk == 0) {
    throw std::invalid_argument("parallel_for_chunks: chunk must be >= 1");
  }
  const std::size_t chunks = (n + options.chunk - 1) / options.chunk;
  const unsigned threads = static_cast<unsigned>(std::min<std::size_t>(
      resolve_thread_count(options.threads), std::max<std::size_t>(chunks, 1)));

  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<char> finished(chunks, 0);
  std::exception_ptr error;
  unsigned running = threads;

  auto cancelled = [&] {
    return stop.load(std::memory_order_relaxed) ||
           (options.cancel != nullptr && options.cancel->requested());
  };

  auto worker = [&] {
    while (!cancelled()) {
      const std::size_t c = next.fetch_add(1, std::memory_order_relaxed);
      if (c >= chunks) {
        break;
      }
      const std::size_t begin = c * options.chunk;
      const std::size_t end = std::min(n, begin + options.chunk);
      try {
        work(begin, end);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) {
          error = std::current_exception();
        }
        stop = true;
        break;
      }
      if (options.progress != nullptr) {
        options.progress->advance(end - begin);
      }
      {
        std::lock_guard lock(mutex);
        finished[c] = 1;
      }
      changed.notify_one();
    }
    {
      std::lock_guard lock(mutex);
      --running;
    }
    changed.notify_one();
  };

  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (unsigned t = 0; t < threads; ++t) {
    pool.emplace_back(worker);
  }

  // The calling thread hands finished chunks to in_order() in index order.
  std::size_t delivered = 0;
  try {
    while (delivered < chunks) {
      {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return finished[delivered] != 0 || running == 0; });
        if (finished[delivered] == 0) {
          break;  // every worker ended (cancelled or failed) before this chunk was done
        }
      }
      const std::size_t begin = delivered * options.chunk;
      in_order(begin, std::min(n, begin + options.chunk));
      ++delivered;
    }
  } catch (...) {
    std::lock_guard lock(mutex);
    if (!error) {
      error = std::current_exception();
    }
    stop = true;
  }
  for (auto& thread : pool) {
    thread.join();
  }
  if (error) {
    std::rethrow_exception(error);
  }
  return std::min(n, delivered * options.chunk);
}

}  // namespace odilab::core
