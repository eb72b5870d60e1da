#include "odilab/plants/sensor.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "odilab/core/error.hpp"

namespace odilab::plants {

void require_valid(const SensorParameters& p) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  core::require_positive("dt", p.dt_s);
  core::require_in_range("noise_sigma", p.noise_sigma_m, 0.0, inf);
  core::require_in_range("quantum", p.quantum_m, 0.0, inf);
  if (p.delay_ticks < 0 || p.delay_ticks > kMaxDelayTicks) {
    throw core::InvalidInput(
        "delay", std::to_string(p.delay_ticks),
        "a whole number of ticks in [0, " + std::to_string(kMaxDelayTicks) + "]");
  }
  core::require_in_range("lowpass", p.lowpass_cutoff_hz, 0.0, inf,
                         "a cutoff frequency in Hz, finite, >= 0 (0: no filter)");
}

namespace {

// Gain of the first-order low-pass filter discretised exactly over one tick (see sensor.hpp).
double lowpass_alpha(double cutoff_hz, double dt_s) {
  return -std::expm1(-2.0 * std::numbers::pi * cutoff_hz * dt_s);
}

}  // namespace

Sensor::Sensor(const SensorParameters& parameters)
    : parameters_((require_valid(parameters), parameters)),
      rng_(parameters.seed),
      line_(static_cast<std::size_t>(parameters.delay_ticks) + 1),
      rate_scale_(1.0 / parameters.dt_s),
      lowpass_alpha_(parameters.lowpass_cutoff_hz > 0
                         ? lowpass_alpha(parameters.lowpass_cutoff_hz, parameters.dt_s)
                         : 1.0) {}

void Sensor::reset() {
  rng_.seed(parameters_.seed);
  normal_.reset();
  tick_ = 0;
  write_ = 0;
  previous_m_ = 0;
  filtered_rate_ = 0;
}

Measurement Sensor::measure(double x_m, double xd_mps) {
  const SensorParameters& p = parameters_;
  double m = x_m;
  if (p.noise_sigma_m > 0) {
    m += p.noise_sigma_m * normal_(rng_);
  }
  if (p.quantum_m > 0) {
    m = p.quantum_m * std::round(m / p.quantum_m);
  }
  double v = xd_mps;
  if (p.finite_difference && tick_ > 0) {
    v = (m - previous_m_) * rate_scale_;
  }
  previous_m_ = m;
  if (tick_ > 0 && lowpass_alpha_ < 1.0) {
    v = filtered_rate_ + lowpass_alpha_ * (v - filtered_rate_);
  }
  filtered_rate_ = v;
  // Ring buffer of delay + 1 slots: write the newest, read the one written `delay` ticks ago
  // (slot 0, the first measurement, until `delay` ticks have passed).
  line_[write_] = {m, v};
  std::size_t read = 0;
  if (tick_ >= p.delay_ticks) {
    read = write_ + 1 == line_.size() ? 0 : write_ + 1;
  }
  write_ = write_ + 1 == line_.size() ? 0 : write_ + 1;
  ++tick_;
  return line_[read];
}

}  // namespace odilab::plants
