#pragma once

/// @file
/// The sensor model between a plant and a sampled controller: additive Gaussian noise on the
/// measured position, quantisation, velocity by finite difference of the measured position, an
/// optional first-order low-pass filter of that velocity, and a delay of a whole number of ticks.
///
/// At tick k (time t_k = t_0 + k dt) with true position x_k:
///   m_k  = Q(x_k + n_k),   n_k ~ N(0, sigma^2) (std::mt19937_64 seeded with `seed`, drawn
///                          with std::normal_distribution, one draw per tick when sigma > 0),
///   Q(z) = quantum * round(z / quantum)  (identity when quantum = 0),
///   v_k  = (m_k - m_{k-1}) / dt  (finite difference, computed as a product with 1/dt; at k = 0:
///   the true initial rate xd_0),
///        or the true rate xd_k when `finite_difference` is false,
///   w_k  = w_{k-1} + alpha (v_k - w_{k-1}),  w_0 = v_0  (low-pass filter of the rate, the exact
///          discretisation over one tick of w' = 2 pi fc (v - w) with v held:
///          alpha = 1 - exp(-2 pi fc dt), fc = lowpass_cutoff_hz; w_k = v_k when fc = 0),
/// and the controller receives (m_{k-d}, w_{k-d}) with d = delay_ticks; before d ticks have
/// passed it receives (m_0, w_0). The same seed gives the same numbers (with the same standard
/// library).

#include <cstdint>
#include <random>
#include <vector>

namespace odilab::plants {

/// Largest delay accepted [ticks].
inline constexpr int kMaxDelayTicks = 100'000;

/// Parameters of Sensor.
struct SensorParameters {
  double dt_s = 0.005;            ///< sampling period [s], finite, > 0
  double noise_sigma_m = 0;       ///< standard deviation of the additive noise [m], finite, >= 0
  double quantum_m = 0;           ///< quantisation step [m], finite, >= 0; 0: none
  int delay_ticks = 0;            ///< delay [ticks], 0 .. kMaxDelayTicks
  std::uint64_t seed = 1;         ///< seed of the noise generator
  bool finite_difference = true;  ///< velocity by finite difference (true) or the true rate
  /// Cutoff frequency of the low-pass filter of the rate [Hz], finite, >= 0; 0: no filter.
  double lowpass_cutoff_hz = 0;
};

/// What the controller receives at one tick.
struct Measurement {
  double x_m = 0;     ///< measured position [m]
  double xd_mps = 0;  ///< estimated rate [m/s]
};

/// Throws core::InvalidInput naming "dt", "noise_sigma", "quantum", "delay" or "lowpass" when
/// out of range.
void require_valid(const SensorParameters& parameters);

/// Sensor model (see the file comment). Allocates its delay line once, at construction; reset()
/// and measure() do not allocate. Copyable.
class Sensor {
 public:
  /// Throws like require_valid().
  explicit Sensor(const SensorParameters& parameters);

  /// Restarts at tick 0: reseeds the generator with parameters().seed and forgets the history.
  void reset();
  /// The measurement delivered at the current tick from the true state (x_m, xd_mps) of this
  /// tick; advances to the next tick. Call once per tick, starting after reset().
  Measurement measure(double x_m, double xd_mps);

  const SensorParameters& parameters() const noexcept { return parameters_; }

 private:
  SensorParameters parameters_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
  std::vector<Measurement> line_;  // ring buffer of delay_ticks + 1 measurements
  long tick_ = 0;
  std::size_t write_ = 0;  // next slot of line_ to write
  double previous_m_ = 0;
  double filtered_rate_ = 0;  // w_{k-1}
  double rate_scale_;         // 1 / dt
  double lowpass_alpha_;      // 1 - exp(-2 pi fc dt); 1 when the filter is off
};

}  // namespace odilab::plants
