#pragma once

/// @file
/// Joint posture task: e = q* - q on the moving joints (floating base excluded); for a
/// continuous joint e is wrapped into [-pi, pi] (the joint turns the short way).

#include "odilab/controller/task.hpp"

#include <vector>

namespace odilab::controller {

class PostureTask final : public Task {
 public:
  /// target: one entry per joint of model.joints() (throws InvalidInput "target" otherwise).
  PostureTask(const core::RobotModel& model, const Eigen::VectorXd& target, const TaskGains& gains,
              std::string name = "posture");
  int dimension() const noexcept override { return static_cast<int>(target_.size()); }
  void evaluate(const core::RobotModel& model, TaskEvaluation& out) const override;
  void set_target(const Eigen::VectorXd& target);
  const Eigen::VectorXd& target() const noexcept { return target_; }

 private:
  Eigen::VectorXd target_;
  std::vector<int> q_index_, v_index_;
  std::vector<bool> continuous_;
};

}  // namespace odilab::controller
