#pragma once

/// @file
/// Adaptive gains (eq. 27) computed once from the activation state (h0, hd0), with the rules
/// for the cases the paper leaves open (docs/method.md, "Adaptive gains").

#include "odilab/analysis/gains.hpp"

#include <string_view>

namespace odilab::analysis {

/// Limits and switches for adaptive_gains().
struct AdaptiveGainsPolicy {
  double kv_min = 1e-2;  ///< [1/s], finite, > 0: smallest Kv (used when not approaching)
  double kv_max = 1e3;   ///< [1/s], finite, >= kv_min: largest Kv (h0 -> 0, h0 <= 0)
  /// xi < 1 is rejected unless true; then the real part of the poles is matched instead of
  /// lambda_2 (-Kv/2 = hd0/h0), for studies of the failing comparison lemma.
  bool allow_underdamped = false;
};

/// Which rule produced the gains (log it with each activation).
enum class AdaptiveGainsRule {
  Eq27,             ///< eq. 27 as written, kv_min <= Kv <= kv_max: lambda_2 = hd0/h0
  RaisedToKvMin,    ///< approaching slowly, eq. 27 gave Kv < kv_min: Kv = kv_min (still viable)
  NotApproaching,   ///< h0 >= 0 and hd0 >= 0: eq. 27 gives Kv <= 0; Kv = kv_min (viable)
  ClampedToKvMax,   ///< h0 >= 0, eq. 27 gave Kv > kv_max (or infinite, h0 = 0): Kv = kv_max;
                    ///< the activation state is then NOT viable for the linear ODE
  AlreadyViolated,  ///< h0 < 0: bound already violated; Kv = kv_max (fastest allowed recovery)
};

/// "eq27", "raised_to_kv_min", "not_approaching", "clamped_to_kv_max", "already_violated".
std::string_view to_string(AdaptiveGainsRule rule);

/// Result of adaptive_gains().
struct AdaptiveGains {
  Gains gains;  ///< Kp = (Kv / (2 xi))^2 in every rule (eq. 27), so damping_ratio = xi
  AdaptiveGainsRule rule;
  /// y(t) >= 0 for all t from the activation state with these gains: true by construction
  /// for Eq27 (the state is on the boundary hd0 = lambda_2 h0; not re-tested, so rounding
  /// cannot flip it), otherwise is_viable(gains, h0, hd0).
  bool viable_at_activation;
};

/// Throws core::InvalidInput naming "kv_min" or "kv_max" when out of range.
void require_valid(const AdaptiveGainsPolicy& policy);

/// Eq. 27 as written: Kv = -2 rate / (1 + sqrt(1 - xi^-2)) [1/s], with rate = hd0/h0 [1/s] and
/// xi >= 1; for xi < 1 the square root is taken as 0. No validation, no clamping.
double eq27_kv(double rate, double xi);

/// Gains from the activation state h0 [m], hd0 [m/s] and the damping ratio xi [-] (eq. 27),
/// with the rules of AdaptiveGainsRule. Throws core::InvalidInput naming "h0", "hd0" (not
/// finite), "xi" (not finite, <= 0, or < 1 without policy.allow_underdamped), "kv_min",
/// "kv_max".
AdaptiveGains adaptive_gains(double h0, double hd0, double xi,
                             const AdaptiveGainsPolicy& policy = {});

}  // namespace odilab::analysis
