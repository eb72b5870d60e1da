#include "odilab/controller/task.hpp"

#include "odilab/core/error.hpp"

#include <cmath>
#include <limits>

namespace odilab::controller {

Task::Task(std::string name, const TaskGains& gains) : name_(std::move(name)) {
  set_gains(gains);
}

void Task::set_gains(const TaskGains& gains) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  core::require_in_range("weight", gains.weight, 0.0, inf);
  core::require_in_range("stiffness", gains.stiffness, 0.0, inf);
  core::require_finite("damping", gains.damping);
  weight_ = gains.weight;
  stiffness_ = gains.stiffness;
  // eq. 12: a negative damping asks for critical damping of xdd = Kp e - Kd xd.
  damping_ = gains.damping < 0.0 ? 2.0 * std::sqrt(gains.stiffness) : gains.damping;
}

void TaskEvaluation::resize(int m, int nv) {
  jacobian.setZero(m, nv);
  drift.setZero(m);
  error.setZero(m);
  velocity.setZero(m);
}

}  // namespace odilab::controller
