#pragma once

/// @file
/// The constraint-space double integrator x'' = u under a zero-order hold, stepped exactly
/// (closed form over a tick) or through core's SUNDIALS wrapper.
///
/// Zero-order hold: the input u is held constant over each tick [t_k, t_k+1]; over a tick of
/// length tau the exact motion is
///   x(t_k + tau)  = x_k + xd_k tau + u tau^2 / 2,
///   xd(t_k + tau) = xd_k + u tau.
/// x is the constrained quantity (a distance or a joint position) [m], xd its rate [m/s].

#include "odilab/core/integrator.hpp"

#include <memory>
#include <string>
#include <string_view>

namespace odilab::plants {

/// State of the double integrator.
struct DoubleIntegratorState {
  double x_m = 0;     ///< position of the constrained quantity [m]
  double xd_mps = 0;  ///< its rate [m/s]
};

/// One exact zero-order-hold step of length `tau_s` [s] (>= 0) with the held input
/// `u_mps2` [m/s^2]. No validation, no allocation.
inline DoubleIntegratorState zoh_step(const DoubleIntegratorState& s, double u_mps2,
                                      double tau_s) noexcept {
  return {s.x_m + s.xd_mps * tau_s + 0.5 * u_mps2 * tau_s * tau_s, s.xd_mps + u_mps2 * tau_s};
}

/// How a plant is stepped over a tick.
enum class Stepping {
  Exact,       ///< closed form of the zero-order hold (zoh_step); the default
  CvodeAdams,  ///< core::Integrator, CVODE Adams, restarted every tick
  CvodeBdf,    ///< core::Integrator, CVODE BDF, restarted every tick
  ArkodeErk,   ///< core::Integrator, ARKODE explicit Runge-Kutta, restarted every tick
};

/// "exact", "cvode-adams", "cvode-bdf" or "arkode-erk".
std::string_view to_string(Stepping stepping);
/// Parses the names of to_string(); throws core::InvalidInput naming `parameter` otherwise.
Stepping parse_stepping(std::string_view text, const std::string& parameter = "stepping");

/// The double integrator x'' = u, stepped tick by tick with the input held constant.
///
/// With a SUNDIALS method the integrator is restarted (core::Integrator::reset) at every
/// step_to() call, because the held input changes discontinuously there, and it stops exactly
/// at the requested time. Movable, not copyable, not thread-safe (one per thread).
class DoubleIntegrator {
 public:
  /// `settings` (tolerances; its `method` field is ignored, `stepping` decides) is used only by
  /// the SUNDIALS methods. Throws core::InvalidInput for settings out of range.
  explicit DoubleIntegrator(Stepping stepping = Stepping::Exact,
                            const core::IntegratorSettings& settings = {});
  ~DoubleIntegrator();
  DoubleIntegrator(DoubleIntegrator&&) noexcept;
  DoubleIntegrator& operator=(DoubleIntegrator&&) noexcept;
  DoubleIntegrator(const DoubleIntegrator&) = delete;
  DoubleIntegrator& operator=(const DoubleIntegrator&) = delete;

  /// Sets time `t0_s` [s] and the state. Throws core::InvalidInput naming "t0", "x0" or "xd0"
  /// if one is not finite.
  void reset(double t0_s, const DoubleIntegratorState& state);

  /// Holds `u_mps2` [m/s^2] from time() to `t_next_s` (>= time()) and advances there.
  /// Returns false if the SUNDIALS integrator failed (message() says why; the state is then the
  /// last good one); always true for Exact. Does not allocate. Throws std::invalid_argument if
  /// t_next_s < time() or u is not finite (a programming error of the caller).
  bool step_to(double t_next_s, double u_mps2);

  double time() const noexcept { return t_s_; }
  const DoubleIntegratorState& state() const noexcept { return state_; }
  Stepping stepping() const noexcept { return stepping_; }
  /// Integrator counters (all zero for Exact).
  core::IntegratorCounters counters() const;
  /// Why the last step_to() failed (empty otherwise).
  const std::string& message() const;

 private:
  struct Sundials;
  Stepping stepping_;
  double t_s_ = 0;
  DoubleIntegratorState state_;
  std::unique_ptr<Sundials> sundials_;  // null for Exact
};

}  // namespace odilab::plants
