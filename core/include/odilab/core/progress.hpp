#pragma once

/// @file
/// A progress bar on stderr for long jobs.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <mutex>
#include <string>

namespace odilab::core {

/// When to draw: only when stderr is a terminal (Auto), always (e.g. in logs), or never.
enum class ProgressMode { Auto, Always, Never };

/// Parses "auto", "always" or "never"; throws InvalidInput naming `parameter`.
ProgressMode parse_progress_mode(const std::string& text,
                                 const std::string& parameter = "progress");

/// `label [#####.....]  42% 4200/10000 1.2e+04/s 0:05 left`, redrawn at most every 200 ms.
/// Each draw starts with '\r' (it overwrites the previous one): the label, a bar of 30 cells
/// ('#' for the fraction done, rounded down, then '.'), the percentage right-aligned in 3
/// columns, done/total (done capped at total), the rate in items per second (3 significant
/// digits) and M:SS of time left, then 3 spaces; the final draw (finish()) shows M:SS elapsed
/// instead and ends the line: `... 0:07 elapsed\n`. An empty job (total 0) is complete.
/// advance() may be called from any thread; drawing never blocks a worker (try-lock).
class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total, ProgressMode mode = ProgressMode::Auto,
              std::FILE* stream = stderr);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void advance(std::size_t n = 1);
  /// Draws the final state and ends the line (also done by the destructor).
  void finish();
  std::size_t done() const noexcept { return done_.load(std::memory_order_relaxed); }
  bool enabled() const noexcept { return enabled_; }

 private:
  void draw(bool final);

  std::string label_;
  std::size_t total_;
  std::FILE* stream_;
  bool enabled_;
  bool finished_ = false;
  std::atomic<std::size_t> done_{0};
  std::mutex draw_mutex_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace odilab::core
