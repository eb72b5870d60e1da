#include "odilab/analysis/gains.hpp"

#include "odilab/core/error.hpp"

#include <cmath>
#include <limits>

namespace odilab::analysis {

void require_valid(const Gains& gains) {
  core::require_positive("kp", gains.kp);
  core::require_in_range("kv", gains.kv, 0.0, std::numeric_limits<double>::infinity());
}

double damping_ratio(const Gains& gains) {
  require_valid(gains);
  return gains.kv / (2.0 * std::sqrt(gains.kp));
}

Gains gains_from_kp_xi(double kp, double xi) {
  core::require_positive("kp", kp);
  core::require_in_range("xi", xi, 0.0, std::numeric_limits<double>::infinity());
  return {kp, 2.0 * xi * std::sqrt(kp)};
}

}  // namespace odilab::analysis
