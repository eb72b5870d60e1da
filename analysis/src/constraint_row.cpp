#include "odilab/analysis/constraint_row.hpp"

#include "odilab/core/error.hpp"

namespace odilab::analysis {

void require_finite(const ConstraintState& state) {
  core::require_finite("h", state.h);
  core::require_finite("hd", state.hd);
  core::require_finite("t", state.t);
  core::require_finite("bound_rate", state.bound_rate);
}

}  // namespace odilab::analysis
