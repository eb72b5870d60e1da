#include "odilab/analysis/velocity_damper_formulation.hpp"

#include "odilab/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace odilab::analysis {

VelocityDamperFormulation::VelocityDamperFormulation(const VelocityDamperParameters& parameters)
    : parameters_(parameters), alpha_(parameters.automatic_damping ? 0.0 : parameters.alpha) {
  core::require_positive("dt", parameters.dt);
  if (parameters.automatic_damping) {
    core::require_positive("h_i", parameters.h_i);
    core::require_in_range("offset", parameters.offset, 0.0,
                           std::numeric_limits<double>::infinity());
  } else {
    core::require_positive("alpha", parameters.alpha);
    if (!(parameters.h_i > 0.0)) {  // +inf allowed: always active
      throw core::InvalidInput("h_i", core::format_number(parameters.h_i), "h_i > 0 (or inf)");
    }
  }
}

RowBound VelocityDamperFormulation::update(const ConstraintState& state) {
  require_finite(state);
  const double hd = state.margin_rate();
  RowBound row;
  if (state.h > parameters_.h_i) {
    active_ = false;
    return row;
  }
  if (!active_) {
    active_ = true;
    row.activated = true;
    if (parameters_.automatic_damping) {
      // xi_d = (d_i - d_s)/(d - d_s) |hd| + offset, frozen at activation; alpha = xi_d / h_i.
      const double h_i = parameters_.h_i;
      const double h0 = std::max(state.h, kMinActivationFraction * h_i);
      const double xi_d = h_i / h0 * std::abs(hd) + parameters_.offset;
      alpha_ = xi_d / h_i;
    }
  }
  const double dt = parameters_.dt;
  row.active = true;
  row.kv = 1.0 / dt;
  row.kp = alpha_ / dt;
  row.hdd_min = -(hd + alpha_ * state.h) / dt;  // eq. 19: hd + dt hdd >= -alpha h
  return row;
}

void VelocityDamperFormulation::reset() {
  active_ = false;
  alpha_ = parameters_.automatic_damping ? 0.0 : parameters_.alpha;
}

}  // namespace odilab::analysis
