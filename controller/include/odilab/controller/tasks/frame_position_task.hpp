#pragma once

/// @file
/// Frame position task: e = p* - p of a point of a frame (its origin plus an offset in the
/// frame), world frame, 3 rows.

#include "odilab/controller/task.hpp"

namespace odilab::controller {

class FramePositionTask final : public Task {
 public:
  /// Throws InvalidInput("frame") for an unknown frame.
  FramePositionTask(const core::RobotModel& model, std::string_view frame,
                    const Eigen::Vector3d& target_world, const TaskGains& gains,
                    const Eigen::Vector3d& offset_in_frame = Eigen::Vector3d::Zero(),
                    std::string name = "");
  int dimension() const noexcept override { return 3; }
  void evaluate(const core::RobotModel& model, TaskEvaluation& out) const override;
  void set_target(const Eigen::Vector3d& target_world) { target_ = target_world; }
  const Eigen::Vector3d& target() const noexcept { return target_; }
  int frame() const noexcept { return frame_; }

 private:
  int frame_;
  Eigen::Vector3d target_, offset_;
  mutable core::Matrix6Xd frame_jacobian_;
};

}  // namespace odilab::controller
