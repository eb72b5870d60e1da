#include "odilab/controller/tasks/com_task.hpp"

#include "odilab/core/error.hpp"

namespace odilab::controller {

ComTask::ComTask(const core::RobotModel& model, const Eigen::Vector3d& target_world,
                 const TaskGains& gains, std::string name)
    : Task(std::move(name), gains), target_(target_world), com_jacobian_(3, model.nv()) {
  for (int i = 0; i < 3; ++i) {
    core::require_finite("target", target_world(i));
  }
}

void ComTask::evaluate(const core::RobotModel& model, TaskEvaluation& out) const {
  model.com_jacobian(com_jacobian_);
  out.jacobian = com_jacobian_;
  out.drift = model.com_jacobian_drift();
  out.error = target_ - model.com();
  out.velocity.noalias() = com_jacobian_ * model.v();
}

}  // namespace odilab::controller
