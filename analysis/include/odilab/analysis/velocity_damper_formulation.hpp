#pragma once

/// @file
/// The velocity damper (eq. 19) of whole-body QP control, fixed and with automatic damping.

#include "odilab/analysis/constraint_row.hpp"

#include <limits>

namespace odilab::analysis {

/// Parameters of VelocityDamperFormulation. The margin is h = d - d_s (distance minus safety
/// distance), the interaction margin h_i = d_i - d_s.
struct VelocityDamperParameters {
  double dt = 0.005;   ///< control period [s], finite, > 0
  double alpha = 1.0;  ///< fixed damper gain [1/s], finite, > 0 (ignored with automatic damping)
  /// Interaction margin d_i - d_s [m], > 0: the row is active when h <= h_i. May be +inf
  /// (always active) for the fixed damper; must be finite with automatic damping.
  double h_i = std::numeric_limits<double>::infinity();
  bool automatic_damping = false;  ///< compute the damping at activation (see the class)
  double offset = 0;               ///< automatic-damping offset [m/s], finite, >= 0
};

/// Floor of h0 / h_i in the automatic damping xi_d (caps h_i / h0 at 1000).
inline constexpr double kMinActivationFraction = 1e-3;

/// Velocity damper: the velocity bound hd >= -alpha h imposed one tick ahead,
/// hd + dt hdd >= -alpha h (eq. 19), i.e. hdd >= -(1/dt) hd - (alpha/dt) h: Kp = alpha/dt,
/// Kv = 1/dt (hd meaning hd - bound_rate throughout).
///
/// Automatic damping (as in whole-body QP libraries): at activation (h <= h_i after h > h_i, or
/// the first tick) the damping xi_d = (h_i / h0) |hd0| + offset [m/s] is computed and frozen,
/// where h_i / h0 = (d_i - d_s)/(d - d_s); while active the row is
/// hd + dt hdd >= -xi_d h / h_i, i.e. alpha = xi_d / h_i, Kp = xi_d/(h_i dt), Kv = 1/dt. At
/// activation the velocity bound -xi_d h0/h_i = -|hd0| - offset h0/h_i is met by hd0, so the
/// row starts feasible. So that xi_d stays finite when activation finds h0 <= 0 (a jumping
/// bound) or h0 -> 0, h0 is replaced by max(h0, kMinActivationFraction h_i) in xi_d.
class VelocityDamperFormulation {
 public:
  /// Throws core::InvalidInput naming "dt", "alpha", "h_i" or "offset".
  explicit VelocityDamperFormulation(const VelocityDamperParameters& parameters);

  /// Row for this tick; updates the activation memory. Throws core::InvalidInput if a state
  /// field is not finite.
  RowBound update(const ConstraintState& state);
  void reset();

  bool active() const { return active_; }
  /// Damper gain alpha [1/s] in use: the fixed alpha, or xi_d / h_i frozen at the last
  /// activation (automatic damping; 0 before the first activation).
  double alpha() const { return alpha_; }
  const VelocityDamperParameters& parameters() const { return parameters_; }

 private:
  VelocityDamperParameters parameters_;
  bool active_ = false;
  double alpha_;
};

}  // namespace odilab::analysis
