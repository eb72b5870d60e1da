#include "odilab/controller/tasks/frame_orientation_task.hpp"

#include "odilab/core/error.hpp"

#include <string>

namespace odilab::controller {

FrameOrientationTask::FrameOrientationTask(const core::RobotModel& model, std::string_view frame,
                                           const Eigen::Matrix3d& target_world,
                                           const TaskGains& gains, std::string name)
    : Task(name.empty() ? "orientation_" + std::string(frame) : std::move(name), gains),
      frame_(model.frame_index(frame)),
      target_(target_world),
      frame_jacobian_(6, model.nv()) {
  const bool finite = target_world.allFinite();
  const bool rotation = finite &&
                        (target_world * target_world.transpose() - Eigen::Matrix3d::Identity())
                                .cwiseAbs()
                                .maxCoeff() < 1e-9 &&
                        target_world.determinant() > 0;
  if (!rotation) {
    throw core::InvalidInput("target", "a matrix that is not a rotation",
                             "a rotation matrix (R R' = I to 1e-9, det R = 1)");
  }
}

void FrameOrientationTask::evaluate(const core::RobotModel& model, TaskEvaluation& out) const {
  // e = log(R* R') in the world frame; its rate is -omega to first order, so the task's
  // velocity is omega and its acceleration omegadot = J_ang vdot + (Jdot v)_ang.
  const Eigen::Matrix3d R = model.frame_pose(frame_).linear();
  const Eigen::AngleAxisd error(Eigen::Matrix3d(target_ * R.transpose()));
  model.frame_jacobian(frame_, frame_jacobian_);
  out.jacobian = frame_jacobian_.topRows<3>();
  out.drift = model.frame_jacobian_drift(frame_).head<3>();
  out.error = error.angle() * error.axis();
  out.velocity = model.frame_velocity(frame_).head<3>();
}

}  // namespace odilab::controller
