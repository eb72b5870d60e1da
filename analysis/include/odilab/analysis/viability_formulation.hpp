#pragma once

/// @file
/// Constant-deceleration viability constraint with switching logic (eq. 21), in the
/// discrete-time form of Del Prete (2018) for joint bounds, applicable to any margin h >= 0.

#include "odilab/analysis/constraint_row.hpp"

#include <limits>

namespace odilab::analysis {

/// Parameters of ViabilityFormulation.
struct ViabilityParameters {
  double dt = 0.005;  ///< control period [s], finite, > 0
  /// Deceleration available to stop before h = 0 [m/s^2], finite, >= 0; 0: estimated at each
  /// activation as max(a_min, hd0^2 / (2 h_d)).
  double a_max = 0;
  /// Activation margin [m], > 0: active when h <= h_d. +inf: always active (joint bounds);
  /// must be finite when a_max = 0.
  double h_d = std::numeric_limits<double>::infinity();
  double a_min = 1e-3;  ///< floor of the estimated deceleration [m/s^2], finite, > 0
};

/// Viability: the margin is viable when braking at constant deceleration a stops before h = 0,
/// hd >= -sqrt(2 a h) (the continuous condition behind eq. 21). Imposed on the state one tick
/// ahead (Del Prete 2018): with w = hd + dt hdd and h+ = h + dt (hd + w) / 2 the rows are
/// w >= -sqrt(2 a h+) and h+ >= 0, whose exact solution is, with w0 = -(2 h / dt + hd):
///   w0 <= 0:  hdd >= (w_min - hd) / dt,  w_min = (a dt - sqrt(a^2 dt^2 - 4 a dt w0)) / 2;
///   w0 > 0:   hdd >= -2 (h + dt hd) / dt^2  (switching: no braking rate is viable any more,
///             e.g. after a bound jump or for h < 0, so the row is the position bound h+ >= 0).
/// The row never is infeasible by itself; an acceleration limit may make the QP infeasible.
/// Reported gains: Kv = 1/dt and the equivalent Kp = -(hdd_min + Kv hd)/h (0 when h = 0).
class ViabilityFormulation {
 public:
  /// Throws core::InvalidInput naming "dt", "a_max", "h_d" or "a_min".
  explicit ViabilityFormulation(const ViabilityParameters& parameters);

  /// Row for this tick; updates the activation memory. Throws core::InvalidInput if a state
  /// field is not finite.
  RowBound update(const ConstraintState& state);
  void reset();

  bool active() const { return active_; }
  /// True when the last active row was the position bound h+ >= 0 (w0 > 0: the braking
  /// condition can no longer hold one tick ahead).
  bool braking() const { return braking_; }
  /// Deceleration a [m/s^2] in use (a_max, or the estimate frozen at the last activation;
  /// 0 before the first activation when estimated).
  double deceleration() const { return deceleration_; }
  const ViabilityParameters& parameters() const { return parameters_; }

 private:
  ViabilityParameters parameters_;
  bool active_ = false;
  bool braking_ = false;
  double deceleration_;
};

}  // namespace odilab::analysis
