#include "odilab/analysis/adaptive_odi_formulation.hpp"

#include "odilab/core/error.hpp"

#include <limits>

namespace odilab::analysis {

AdaptiveOdiFormulation::AdaptiveOdiFormulation(const AdaptiveOdiParameters& parameters)
    : parameters_(parameters) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (parameters.policy.allow_underdamped) {
    core::require_positive("xi", parameters.xi);
  } else {
    core::require_in_range("xi", parameters.xi, 1.0, inf,
                           "xi >= 1 (critically damped or overdamped)");
  }
  core::require_positive("h_d", parameters.h_d);
  core::require_in_range("phi_p", parameters.phi_p, 0.0, inf);
  core::require_in_range("phi_v", parameters.phi_v, 0.0, inf);
  require_valid(parameters.policy);
}

RowBound AdaptiveOdiFormulation::update(const ConstraintState& state) {
  require_finite(state);
  const double hd = state.margin_rate();
  RowBound row;
  if (state.h > parameters_.h_d) {
    active_ = false;
    return row;
  }
  if (!active_) {
    // (Re-)activation: eq. 27 gains from the current state, frozen until h leaves the margin.
    activation_ = AdaptiveOdiActivation{
        state.t, state.h, hd, adaptive_gains(state.h, hd, parameters_.xi, parameters_.policy)};
    active_ = true;
    row.activated = true;
  }
  const NonlinearGains gains{activation_->gains.gains, parameters_.phi_p, parameters_.phi_v,
                             parameters_.h_d};
  row.active = true;
  row.kp = gains.kp_eq(state.h);  // eq. 28
  row.kv = gains.kv_eq(state.h);  // eq. 29
  row.hdd_min = -row.kv * hd - row.kp * state.h;
  return row;
}

void AdaptiveOdiFormulation::reset() {
  active_ = false;
  activation_.reset();
}

}  // namespace odilab::analysis
