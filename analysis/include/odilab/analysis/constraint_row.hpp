#pragma once

/// @file
/// What every formulation takes (a scalar constraint state) and gives (a lower bound on hdd).
///
/// Convention: the constraint is margin(t) = h >= 0, e.g. h = q - q_min(t) or h = d - d_s.
/// `hd` is the rate of the constrained quantity itself (e.g. qd, or the distance rate), and
/// `bound_rate` the rate of a time-varying bound (0 for a fixed bound), so that the rate of the
/// margin is hd - bound_rate: this is the value every formulation uses as "hd" in its row.
/// RowBound::hdd_min bounds the second derivative of the margin; the controller's row on the
/// quantity itself is qdd >= hdd_min + (the bound's acceleration).

#include <limits>

namespace odilab::analysis {

/// Scalar constraint state at one control tick.
struct ConstraintState {
  double h = 0;           ///< margin [m] (or [rad]); h < 0: violated
  double hd = 0;          ///< rate of the constrained quantity [m/s]
  double t = 0;           ///< time [s]
  double bound_rate = 0;  ///< rate of the bound [m/s]; 0 for a fixed bound

  /// Rate of the margin [m/s].
  double margin_rate() const { return hd - bound_rate; }
};

/// The QP row hdd >= hdd_min when active (no row otherwise).
///
/// Every formulation also reports gains such that hdd_min = -kv (hd - bound_rate) - kp h holds
/// (its Kp, Kv, or their equivalent for the velocity damper and viability rows); both are 0
/// when inactive.
struct RowBound {
  bool active = false;     ///< the row is in the QP this tick
  bool activated = false;  ///< this tick is an activation (first, or after leaving the margin)
  double hdd_min = -std::numeric_limits<double>::infinity();  ///< [m/s^2]; -inf when inactive
  double kp = 0;                                              ///< [1/s^2]
  double kv = 0;                                              ///< [1/s]
};

/// Throws core::InvalidInput naming "h", "hd", "t" or "bound_rate" if one is not finite.
void require_finite(const ConstraintState& state);

}  // namespace odilab::analysis
