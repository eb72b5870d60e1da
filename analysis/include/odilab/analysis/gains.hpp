#pragma once

/// @file
/// Gains of the saturated ODE y'' + Kv y' + Kp y = 0 and their damping ratio.

namespace odilab::analysis {

/// Stiffness and damping of the second-order ODI hdd + Kv hd + Kp h >= 0.
struct Gains {
  double kp;  ///< Kp [1/s^2], finite, > 0
  double kv;  ///< Kv [1/s], finite, >= 0 (0: undamped)
};

/// Throws core::InvalidInput naming "kp" (unless finite and > 0) or "kv" (unless finite, >= 0).
void require_valid(const Gains& gains);

/// Damping ratio xi = Kv / (2 sqrt(Kp)) [-]. Throws like require_valid().
double damping_ratio(const Gains& gains);

/// Gains with Kp = `kp` [1/s^2] and Kv = 2 xi sqrt(Kp) [1/s]. Throws core::InvalidInput naming
/// "kp" (unless finite, > 0) or "xi" (unless finite, >= 0).
Gains gains_from_kp_xi(double kp, double xi);

}  // namespace odilab::analysis
