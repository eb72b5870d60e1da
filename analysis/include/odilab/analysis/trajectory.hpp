#pragma once

/// @file
/// Trajectories of the saturated ODE h'' + Kv_eq(h) h' + Kp_eq(h) h = 0: closed-form samples
/// for linear gains, numerical samples and the numerical minimum with core::Integrator.

#include "odilab/analysis/gains.hpp"
#include "odilab/analysis/nonlinear_gains.hpp"
#include "odilab/core/integrator.hpp"

#include <memory>
#include <string>
#include <vector>

namespace odilab::analysis {

/// One sample of a trajectory (CSV columns t_s, h_m, hd_mps, hdd_mps2).
struct TrajectorySample {
  double t_s;
  double h_m;
  double hd_mps;
  double hdd_mps2;
};

/// Sample times t_k = k dt, k = 0 .. K, K = floor(t_end / dt) (with a relative guard of 1e-9
/// so that t_end = K dt is included despite rounding). Throws core::InvalidInput naming
/// "t_end" (finite, >= 0), "dt" (finite, > 0) or "samples" (more than 100 million).
long sample_count(double t_end, double dt);

/// Closed-form samples of the linear saturated ODE (see SaturatedOde). Throws like
/// SaturatedOde and sample_count().
std::vector<TrajectorySample> closed_form_trajectory(const Gains& gains, double h0, double hd0,
                                                     double t_end, double dt);

/// Where the numerical minimum of h over [0, t_end] is.
enum class MinimumLocation {
  Start,     ///< t = 0
  Interior,  ///< at an event h' = 0 rising (a local minimum) in (0, t_end)
  End,       ///< t = t_end (h still decreasing at the end of the horizon)
};

/// "start", "interior" or "end".
const char* to_string(MinimumLocation location);

/// Numerical minimum of h over [0, t_end]. A numerical result: its accuracy is that of the
/// integrator tolerances, and "viable" only covers the horizon.
struct NumericalMinimum {
  double t_s = 0;      ///< time of min h [s]
  double value_m = 0;  ///< min h over [0, t_end] [m]
  MinimumLocation location = MinimumLocation::Start;
  double h_end_m = 0;                 ///< h(t_end) [m]
  double hd_end_mps = 0;              ///< h'(t_end) [m/s]
  bool viable = false;                ///< value_m >= 0 (numerical verdict over the horizon)
  bool completed = false;             ///< false if the integrator failed; then see message
  std::string message;                ///< integrator message on failure, empty otherwise
  core::IntegratorCounters counters;  ///< work of this trajectory only
};

/// Numerically sampled trajectory.
struct SampledTrajectory {
  std::vector<TrajectorySample> samples;  ///< t_k = k dt (see sample_count())
  bool completed = false;                 ///< false if the integrator failed (samples stop there)
  std::string message;                    ///< integrator message on failure
  core::IntegratorCounters counters;      ///< work of this trajectory only
};

/// Integrates the (nonlinear) saturated ODE as x = (h, h'). Reuse one instance for many
/// initial states: it keeps its SUNDIALS memory. Not thread-safe (one per thread); movable.
class TrajectoryIntegrator {
 public:
  /// Throws core::InvalidInput for invalid gains (require_valid()) or integrator settings.
  explicit TrajectoryIntegrator(const NonlinearGains& gains,
                                const core::IntegratorSettings& settings = {});
  ~TrajectoryIntegrator();
  TrajectoryIntegrator(const TrajectoryIntegrator&) = delete;
  TrajectoryIntegrator& operator=(const TrajectoryIntegrator&) = delete;
  TrajectoryIntegrator(TrajectoryIntegrator&&) noexcept;
  TrajectoryIntegrator& operator=(TrajectoryIntegrator&&) noexcept;

  /// Replaces the gains for the next trajectories. Throws like the constructor.
  void set_gains(const NonlinearGains& gains);
  const NonlinearGains& gains() const;

  /// Minimum of h over [0, t_end] from (h0 [m], hd0 [m/s]): the smallest of h(0), h at every
  /// rising zero of h' (located by the integrator's event search) and h(t_end). Ties prefer
  /// Start, then Interior, then End. Throws core::InvalidInput naming "h0", "hd0" or "t_end"
  /// (finite, > 0).
  NumericalMinimum minimum(double h0, double hd0, double t_end);

  /// Samples at t_k = k dt up to t_end. Throws like minimum() and sample_count().
  SampledTrajectory sample(double h0, double hd0, double t_end, double dt);

  /// Counters accumulated over every trajectory of this instance.
  const core::IntegratorCounters& counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One-shot convenience for TrajectoryIntegrator(gains, settings).minimum(h0, hd0, t_end).
NumericalMinimum numerical_minimum(const NonlinearGains& gains, double h0, double hd0, double t_end,
                                   const core::IntegratorSettings& settings = {});

}  // namespace odilab::analysis
