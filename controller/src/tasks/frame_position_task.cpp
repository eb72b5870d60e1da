#include "odilab/controller/tasks/frame_position_task.hpp"

#include "odilab/core/error.hpp"

#include <string>

namespace odilab::controller {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d s;
  s << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return s;
}

}  // namespace

FramePositionTask::FramePositionTask(const core::RobotModel& model, std::string_view frame,
                                     const Eigen::Vector3d& target_world, const TaskGains& gains,
                                     const Eigen::Vector3d& offset_in_frame, std::string name)
    : Task(name.empty() ? "position_" + std::string(frame) : std::move(name), gains),
      frame_(model.frame_index(frame)),
      target_(target_world),
      offset_(offset_in_frame),
      frame_jacobian_(6, model.nv()) {
  for (int i = 0; i < 3; ++i) {
    core::require_finite("target", target_world(i));
    core::require_finite("offset", offset_in_frame(i));
  }
}

void FramePositionTask::evaluate(const core::RobotModel& model, TaskEvaluation& out) const {
  // Point p = o + r, r = R offset: pdot = odot + omega x r, so J = J_lin - [r]x J_ang, and
  // pddot = J vdot + (Jdot v)_lin + (Jdot v)_ang x r + omega x (omega x r).
  const Eigen::Isometry3d pose = model.frame_pose(frame_);
  const Eigen::Vector3d r = pose.linear() * offset_;
  model.frame_jacobian(frame_, frame_jacobian_);
  const core::Vector6d drift = model.frame_jacobian_drift(frame_);
  const core::Vector6d twist = model.frame_velocity(frame_);
  const Eigen::Vector3d omega = twist.head<3>();
  out.jacobian = frame_jacobian_.bottomRows<3>();
  out.jacobian.noalias() -= skew(r) * frame_jacobian_.topRows<3>();
  out.drift = drift.tail<3>() + drift.head<3>().cross(r) + omega.cross(omega.cross(r));
  out.error = target_ - (pose.translation() + r);
  out.velocity = twist.tail<3>() + omega.cross(r);
}

}  // namespace odilab::controller
