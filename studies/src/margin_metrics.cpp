#include "odilab/studies/margin_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace odilab::studies {

double chattering_index(double total_variation, long active_ticks, double dt_s) {
  return active_ticks > 0 ? total_variation / (dt_s * static_cast<double>(active_ticks)) : 0.0;
}

void MarginAccumulator::observe(double h, double value) noexcept {
  min_h_ = std::min(min_h_, h);
  min_value_ = std::min(min_value_, value);
  if (h < -kViolationTolerance) {
    violated_ = true;
  }
}

void MarginAccumulator::observe_rate(double hd) noexcept {
  rate_[2] = rate_[1];
  rate_[1] = rate_[0];
  rate_[0] = hd;
  ++rate_ticks_;
  if (stop_start_ >= 0 && hd >= -kStopRate) {
    longest_stop_ = std::max(longest_stop_, rate_ticks_ - 1 - stop_start_);
    stop_start_ = -1;
  }
}

void MarginAccumulator::observe_minimum(double h) noexcept {
  min_h_ = std::min(min_h_, h);
}

void MarginAccumulator::end_tick() noexcept {
  last_violated_ = violated_;
  if (violated_) {
    ++violation_ticks_;
  }
  violated_ = false;
}

void MarginAccumulator::command(bool activated, bool active, double u) noexcept {
  if (activated) {
    ++activations_;
    // The rate of this tick was observed before the command: an approach starts a stop.
    if (rate_ticks_ > 0 && rate_[0] < -kStopRate && stop_start_ < 0) {
      stop_start_ = rate_ticks_ - 1;
    }
  }
  if (active) {
    ++active_ticks_;
    if (rate_ticks_ >= 3) {
      jerk_sum_ += std::abs(rate_[0] - 2.0 * rate_[1] + rate_[2]);
      ++jerk_terms_;
    }
    if (previous_active_) {
      total_variation_ += std::abs(u - previous_u_);
    }
    previous_u_ = u;
  }
  previous_active_ = active;
}

void MarginAccumulator::merge_commands(const MarginAccumulator& row) noexcept {
  activations_ += row.activations_;
  active_ticks_ += row.active_ticks_;
  total_variation_ += row.total_variation_;
  jerk_sum_ += row.jerk_sum_;
  jerk_terms_ += row.jerk_terms_;
  longest_stop_ = std::max(longest_stop_, row.longest_stop_);
  open_stop_ = open_stop_ || row.open_stop_ || row.stop_start_ >= 0;
}

MarginMetrics MarginAccumulator::result(double dt_s) const noexcept {
  MarginMetrics m;
  m.min_h = min_h_;
  m.max_violation = std::max(0.0, -min_h_);
  m.time_in_violation_s = dt_s * static_cast<double>(violation_ticks_);
  m.min_value = min_value_;
  m.chattering = chattering_index(total_variation_, active_ticks_, dt_s);
  m.rate_jerk =
      jerk_terms_ > 0 ? jerk_sum_ / (dt_s * dt_s * static_cast<double>(jerk_terms_)) : 0.0;
  m.time_to_stop_s = open_stop_ || stop_start_ >= 0 ? std::numeric_limits<double>::infinity()
                                                    : dt_s * static_cast<double>(longest_stop_);
  m.activations = activations_;
  m.active_ticks = active_ticks_;
  return m;
}

}  // namespace odilab::studies
