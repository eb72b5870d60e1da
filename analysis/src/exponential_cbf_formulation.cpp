#include "odilab/analysis/exponential_cbf_formulation.hpp"

#include "odilab/core/error.hpp"

namespace odilab::analysis {

ExponentialCbfFormulation::ExponentialCbfFormulation(const ExponentialCbfParameters& parameters)
    : parameters_(parameters) {
  core::require_positive("p1", parameters.p1);
  core::require_positive("p2", parameters.p2);
  if (!(parameters.h_d > 0.0)) {  // +inf allowed: always active
    throw core::InvalidInput("h_d", core::format_number(parameters.h_d), "h_d > 0 (or inf)");
  }
}

RowBound ExponentialCbfFormulation::update(const ConstraintState& state) {
  require_finite(state);
  RowBound row;
  if (state.h > parameters_.h_d) {
    active_ = false;
    return row;
  }
  row.activated = !active_;
  active_ = true;
  row.active = true;
  row.kv = parameters_.p1 + parameters_.p2;
  row.kp = parameters_.p1 * parameters_.p2;
  row.hdd_min = -row.kv * state.margin_rate() - row.kp * state.h;  // poles at -p1, -p2
  return row;
}

void ExponentialCbfFormulation::reset() {
  active_ = false;
}

}  // namespace odilab::analysis
