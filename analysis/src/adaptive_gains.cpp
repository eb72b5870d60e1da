#include "odilab/analysis/adaptive_gains.hpp"

#include "odilab/analysis/saturated_ode.hpp"
#include "odilab/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace odilab::analysis {
namespace {

// Kp = (Kv / (2 xi))^2 (eq. 27).
Gains with_xi(double kv, double xi) {
  const double sqrt_kp = kv / (2.0 * xi);
  return {sqrt_kp * sqrt_kp, kv};
}

}  // namespace

std::string_view to_string(AdaptiveGainsRule rule) {
  switch (rule) {
    case AdaptiveGainsRule::Eq27:
      return "eq27";
    case AdaptiveGainsRule::RaisedToKvMin:
      return "raised_to_kv_min";
    case AdaptiveGainsRule::NotApproaching:
      return "not_approaching";
    case AdaptiveGainsRule::ClampedToKvMax:
      return "clamped_to_kv_max";
    case AdaptiveGainsRule::AlreadyViolated:
      return "already_violated";
  }
  return "unknown";
}

void require_valid(const AdaptiveGainsPolicy& policy) {
  core::require_positive("kv_min", policy.kv_min);
  if (!(std::isfinite(policy.kv_max) && policy.kv_max >= policy.kv_min)) {
    // Built only on failure: adaptive_gains() runs at every activation of a control loop.
    throw core::InvalidInput(
        "kv_max", core::format_number(policy.kv_max),
        "kv_min <= kv_max, finite (kv_min = " + core::format_number(policy.kv_min) + ")");
  }
}

double eq27_kv(double rate, double xi) {
  const double root = xi > 1.0 ? std::sqrt(1.0 - 1.0 / (xi * xi)) : 0.0;
  return -2.0 * rate / (1.0 + root);  // eq. 27
}

AdaptiveGains adaptive_gains(double h0, double hd0, double xi, const AdaptiveGainsPolicy& policy) {
  core::require_finite("h0", h0);
  core::require_finite("hd0", hd0);
  if (policy.allow_underdamped) {
    core::require_positive("xi", xi);
  } else {
    core::require_in_range("xi", xi, 1.0, std::numeric_limits<double>::max(),
                           "xi >= 1 (critically damped or overdamped)");
  }
  require_valid(policy);

  AdaptiveGains result{};
  if (h0 < 0.0) {
    result.gains = with_xi(policy.kv_max, xi);
    result.rule = AdaptiveGainsRule::AlreadyViolated;
  } else if (hd0 >= 0.0) {
    result.gains = with_xi(policy.kv_min, xi);
    result.rule = AdaptiveGainsRule::NotApproaching;
  } else {
    // h0 >= 0, hd0 < 0: eq. 27 with lambda_2 = hd0 / h0 (+inf Kv at h0 = 0).
    const double kv = h0 > 0.0 ? eq27_kv(hd0 / h0, xi) : std::numeric_limits<double>::infinity();
    if (kv > policy.kv_max) {
      result.gains = with_xi(policy.kv_max, xi);
      result.rule = AdaptiveGainsRule::ClampedToKvMax;
    } else if (kv < policy.kv_min) {
      result.gains = with_xi(policy.kv_min, xi);
      result.rule = AdaptiveGainsRule::RaisedToKvMin;
    } else {
      result.gains = with_xi(kv, xi);
      result.rule = AdaptiveGainsRule::Eq27;
    }
  }
  result.viable_at_activation =
      result.rule == AdaptiveGainsRule::Eq27 && xi >= 1.0 ? true : is_viable(result.gains, h0, hd0);
  return result;
}

}  // namespace odilab::analysis
