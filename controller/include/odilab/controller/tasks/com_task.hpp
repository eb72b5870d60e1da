#pragma once

/// @file
/// Centre-of-mass task: e = c* - c, world frame, 3 rows.

#include "odilab/controller/task.hpp"

namespace odilab::controller {

class ComTask final : public Task {
 public:
  ComTask(const core::RobotModel& model, const Eigen::Vector3d& target_world,
          const TaskGains& gains, std::string name = "com");
  int dimension() const noexcept override { return 3; }
  void evaluate(const core::RobotModel& model, TaskEvaluation& out) const override;
  void set_target(const Eigen::Vector3d& target_world) { target_ = target_world; }

 private:
  Eigen::Vector3d target_;
  mutable core::Matrix3Xd com_jacobian_;
};

}  // namespace odilab::controller
