#include "odilab/analysis/nonlinear_gains.hpp"

#include "odilab/core/error.hpp"

#include <limits>

namespace odilab::analysis {

void require_valid(const NonlinearGains& gains) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  require_valid(gains.base);
  core::require_in_range("phi_p", gains.phi_p, 0.0, inf);
  core::require_in_range("phi_v", gains.phi_v, 0.0, inf);
  core::require_in_range("h_d", gains.h_d, 0.0, inf);
}

}  // namespace odilab::analysis
