#include "odilab/analysis/viability_formulation.hpp"

#include "odilab/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace odilab::analysis {

ViabilityFormulation::ViabilityFormulation(const ViabilityParameters& parameters)
    : parameters_(parameters), deceleration_(parameters.a_max) {
  core::require_positive("dt", parameters.dt);
  core::require_in_range("a_max", parameters.a_max, 0.0, std::numeric_limits<double>::max());
  core::require_positive("a_min", parameters.a_min);
  if (parameters.a_max == 0.0) {
    core::require_positive("h_d", parameters.h_d);  // the estimate needs a finite margin
  } else if (!(parameters.h_d > 0.0)) {
    throw core::InvalidInput("h_d", core::format_number(parameters.h_d), "h_d > 0 (or inf)");
  }
}

RowBound ViabilityFormulation::update(const ConstraintState& state) {
  require_finite(state);
  const double hd = state.margin_rate();
  RowBound row;
  if (state.h > parameters_.h_d) {
    active_ = false;
    return row;
  }
  if (!active_) {
    active_ = true;
    row.activated = true;
    if (parameters_.a_max == 0.0) {
      // The paper's extension of eq. 21 to distances: the constant deceleration that stops an
      // approach at hd0 within the activation margin, hdd_const = hd0^2 / (2 h_d).
      const double approach = std::min(hd, 0.0);
      deceleration_ = std::max(parameters_.a_min, approach * approach / (2.0 * parameters_.h_d));
    }
  }
  const double a = deceleration_;
  const double dt = parameters_.dt;
  const double h = state.h;
  // Next-tick viability (Del Prete 2018), with w = hd + dt hdd the next rate and
  // h+ = h + dt (hd + w) / 2 the next margin: w >= -sqrt(2 a h+) and h+ >= 0. The second is
  // w >= w0 = -(2 h / dt + hd). For w < 0 the first is w^2 - a dt w - (2 a h + a dt hd) <= 0,
  // roots (a dt -/+ sqrt(D)) / 2 with D = a^2 dt^2 - 4 a dt w0; for w >= 0 it holds whenever
  // h+ >= 0. Hence (continuous limit hd >= -sqrt(2 a h)):
  //   w0 <= 0: w >= w_min = (a dt - sqrt(D)) / 2   (w_min <= 0, and D >= a^2 dt^2 > 0);
  //   w0 > 0:  w >= w0, i.e. hdd >= -2 (h + dt hd) / dt^2: no w < 0 is viable any more, the
  //            row switches to the position bound h+ >= 0 (eq. 21's switching).
  const double w0 = -(2.0 * h / dt + hd);
  braking_ = w0 > 0.0;
  row.active = true;
  row.kv = 1.0 / dt;
  if (braking_) {
    row.hdd_min = (w0 - hd) / dt;
  } else {
    const double discriminant = a * a * dt * dt - 4.0 * a * dt * w0;
    const double w_min = 0.5 * (a * dt - std::sqrt(discriminant));
    row.hdd_min = (w_min - hd) / dt;
  }
  row.kp = state.h != 0.0 ? -(row.hdd_min + row.kv * hd) / state.h : 0.0;
  return row;
}

void ViabilityFormulation::reset() {
  active_ = false;
  braking_ = false;
  deceleration_ = parameters_.a_max;
}

}  // namespace odilab::analysis
