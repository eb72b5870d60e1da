#pragma once

/// @file
/// The adaptive-gains ODI of the seed paper: hdd >= -Kv_eq(h) hd - Kp_eq(h) h (eqs. 27-29).

#include "odilab/analysis/adaptive_gains.hpp"
#include "odilab/analysis/constraint_row.hpp"
#include "odilab/analysis/nonlinear_gains.hpp"

#include <optional>

namespace odilab::analysis {

/// Parameters of AdaptiveOdiFormulation.
struct AdaptiveOdiParameters {
  double xi = 1.0;    ///< damping ratio [-], >= 1 unless policy.allow_underdamped (then > 0)
  double h_d = 0.04;  ///< activation margin [m], finite, > 0: the row is inserted when h <= h_d
  double phi_p = 0;   ///< spring density [1/m] (eq. 28), >= 0; 0: linear
  double phi_v = 0;   ///< damper density [1/m] (eq. 29), >= 0; 0: linear
  AdaptiveGainsPolicy policy;  ///< rules for the edge cases of eq. 27
};

/// What was frozen at the last activation.
struct AdaptiveOdiActivation {
  double t_s;           ///< activation time [s]
  double h0_m;          ///< margin at activation [m]
  double hd0_mps;       ///< margin rate at activation [m/s]
  AdaptiveGains gains;  ///< eq. 27 gains and the rule applied
};

/// Adaptive-gains ODI. Inactive while h > h_d. On the first tick with h <= h_d (activation, and
/// again on every re-activation after h went above h_d) it computes eq. 27 gains from
/// (h, hd - bound_rate) and freezes them; while active the row is
/// hdd >= -Kv_eq(h) (hd - bound_rate) - Kp_eq(h) h with eqs. 28-29 on the frozen gains
/// (Kp_eq = Kp, Kv_eq = Kv when phi_p = phi_v = 0).
class AdaptiveOdiFormulation {
 public:
  /// Throws core::InvalidInput naming "xi", "h_d", "phi_p", "phi_v", "kv_min" or "kv_max".
  explicit AdaptiveOdiFormulation(const AdaptiveOdiParameters& parameters);

  /// Row for this tick; updates the activation memory. Throws core::InvalidInput if a state
  /// field is not finite.
  RowBound update(const ConstraintState& state);
  /// Forgets the activation: the next update() with h <= h_d activates afresh.
  void reset();

  bool active() const { return active_; }
  /// The last activation (kept after deactivation, cleared by reset()).
  const std::optional<AdaptiveOdiActivation>& activation() const { return activation_; }
  const AdaptiveOdiParameters& parameters() const { return parameters_; }

 private:
  AdaptiveOdiParameters parameters_;
  bool active_ = false;
  std::optional<AdaptiveOdiActivation> activation_;
};

}  // namespace odilab::analysis
