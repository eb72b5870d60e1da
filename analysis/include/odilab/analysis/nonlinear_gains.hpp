#pragma once

/// @file
/// Nonlinear gains (eqs. 28-30): stiffness and damping grow linearly as h goes below h_d.

#include "odilab/analysis/gains.hpp"

#include <algorithm>
#include <cmath>

namespace odilab::analysis {

/// Kp_eq(h) = Kp [1 + phi_p (h_d - h)] (eq. 28), Kv_eq(h) = Kv [1 + phi_v (h_d - h)] (eq. 29).
///
/// Domain: the formulas are those of the paper for h <= h_d (factors >= 1). Above h_d the
/// factors are held at 1 (the base gains), i.e. (h_d - h) is replaced by max(0, h_d - h):
/// continuous at h_d, and gains never become zero or negative (which the raw formula gives
/// for h >= h_d + 1/phi). phi_p = phi_v = 0 gives the linear gains.
struct NonlinearGains {
  Gains base{};      ///< Kp, Kv (e.g. from eq. 27)
  double phi_p = 0;  ///< spring density [1/m], finite, >= 0
  double phi_v = 0;  ///< damper density [1/m], finite, >= 0
  double h_d = 0;    ///< safety margin where the gains start growing [m], finite, >= 0

  /// Depth below the margin, max(0, h_d - h) [m].
  double depth(double h) const { return std::max(0.0, h_d - h); }
  /// Kp_eq(h) [1/s^2] (eq. 28).
  double kp_eq(double h) const { return base.kp * (1.0 + phi_p * depth(h)); }
  /// Kv_eq(h) [1/s] (eq. 29).
  double kv_eq(double h) const { return base.kv * (1.0 + phi_v * depth(h)); }
  /// Both gains at h.
  Gains at(double h) const { return {kp_eq(h), kv_eq(h)}; }
  /// xi_eq(h) = xi (1 + phi_v (h_d - h)) / sqrt(1 + phi_p (h_d - h)) [-] (eq. 30),
  /// equal to Kv_eq / (2 sqrt(Kp_eq)).
  double xi_eq(double h) const {
    const double xi = base.kv / (2.0 * std::sqrt(base.kp));
    return xi * (1.0 + phi_v * depth(h)) / std::sqrt(1.0 + phi_p * depth(h));  // eq. 30
  }
  /// True when phi_p = phi_v = 0 (closed forms apply).
  bool is_linear() const { return phi_p == 0.0 && phi_v == 0.0; }
};

/// Throws core::InvalidInput naming "kp", "kv", "phi_p", "phi_v" or "h_d" when out of range.
void require_valid(const NonlinearGains& gains);

}  // namespace odilab::analysis
