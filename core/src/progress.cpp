#include "odilab/core/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>

#include "odilab/core/error.hpp"

namespace odilab::core {

ProgressMode parse_progress_mode(const std::string& text, const std::string& parameter) {
  if (text == "auto") {
    return ProgressMode::Auto;
  }
  if (text == "always") {
    return ProgressMode::Always;
  }
  if (text == "never") {
    return ProgressMode::Never;
  }
  throw InvalidInput(parameter, fmt::format("'{}'", text), "auto, always or never");
}

ProgressBar::ProgressBar(std::string label, std::size_t total, ProgressMode mode, std::FILE* stream)
    : label_(std::move(label)),
      total_(total),
      stream_(stream),
      enabled_(mode == ProgressMode::Always ||
               (mode == ProgressMode::Auto && ::isatty(::fileno(stream)) != 0)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() {
  finish();
}

void ProgressBar::advance(std::size_t n) {
  done_.fetch_add(n, std::memory_order_relaxed);
  if (!enabled_) {
    return;
  }
  std::unique_lock lock(draw_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ >= std::chrono::milliseconds(200)) {
    last_draw_ = now;
    draw(false);
  }
}

void ProgressBar::finish() {
  std::lock_guard lock(draw_mutex_);
  if (finished_) {
    return;
  }
  finished_ = true;
  if (enabled_) {
    draw(true);
  }
}

void ProgressBar::draw(bool final) {
  const std::size_t done = std::min(done_.load(std::memory_order_relaxed), total_);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fraction =
      total_ == 0 ? 1.0 : static_cast<double>(done) / static_cast<double>(total_);
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth);
  const double rate = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
  const double left = rate > 0.0 ? static_cast<double>(total_ - done) / rate : 0.0;
  const auto seconds = static_cast<long>(final ? elapsed : left);
  fmt::print(stream_, "\r{} [{}{}] {:3.0f}% {}/{} {:.3g}/s {}:{:02d} {}", label_,
             std::string(static_cast<std::size_t>(filled), '#'),
             std::string(static_cast<std::size_t>(kWidth - filled), '.'), 100.0 * fraction, done,
             total_, rate, seconds / 60, seconds % 60, final ? "elapsed\n" : "left   ");
  std::fflush(stream_);
}

}  // namespace odilab::core
