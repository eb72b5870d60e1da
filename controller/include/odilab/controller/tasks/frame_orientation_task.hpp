#pragma once

/// @file
/// Frame orientation task: e = log(R* R') as a rotation vector in the world frame, 3 rows,
/// velocity omega (the angular part of the frame Jacobian).

#include "odilab/controller/task.hpp"

#include <Eigen/Geometry>

namespace odilab::controller {

class FrameOrientationTask final : public Task {
 public:
  FrameOrientationTask(const core::RobotModel& model, std::string_view frame,
                       const Eigen::Matrix3d& target_world, const TaskGains& gains,
                       std::string name = "");
  int dimension() const noexcept override { return 3; }
  void evaluate(const core::RobotModel& model, TaskEvaluation& out) const override;
  void set_target(const Eigen::Matrix3d& target_world) { target_ = target_world; }
  int frame() const noexcept { return frame_; }

 private:
  int frame_;
  Eigen::Matrix3d target_;
  mutable core::Matrix6Xd frame_jacobian_;
};

}  // namespace odilab::controller
