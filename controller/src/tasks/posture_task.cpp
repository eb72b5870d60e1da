#include "odilab/controller/tasks/posture_task.hpp"

#include "odilab/core/error.hpp"

#include <cmath>
#include <numbers>
#include <string>

namespace odilab::controller {

PostureTask::PostureTask(const core::RobotModel& model, const Eigen::VectorXd& target,
                         const TaskGains& gains, std::string name)
    : Task(std::move(name), gains) {
  for (const core::JointInfo& joint : model.joints()) {
    q_index_.push_back(joint.q_index);
    v_index_.push_back(joint.v_index);
    continuous_.push_back(joint.type == core::JointType::kContinuous);
  }
  set_target(target);
}

void PostureTask::set_target(const Eigen::VectorXd& target) {
  if (target.size() != static_cast<Eigen::Index>(q_index_.size())) {
    throw core::InvalidInput("target", std::to_string(target.size()) + " entries",
                             std::to_string(q_index_.size()) + " entries, one per joint");
  }
  for (Eigen::Index i = 0; i < target.size(); ++i) {
    core::require_finite("target", target(i));
  }
  target_ = target;
}

void PostureTask::evaluate(const core::RobotModel& model, TaskEvaluation& out) const {
  const Eigen::VectorXd& q = model.q();
  const Eigen::VectorXd& v = model.v();
  out.jacobian.setZero();
  out.drift.setZero();  // x = q_j is linear in q: no drift
  for (std::size_t i = 0; i < q_index_.size(); ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    out.jacobian(row, v_index_[i]) = 1.0;
    const double e = target_(row) - q(q_index_[i]);
    // A continuous joint turns the short way: its error wrapped into [-pi, pi].
    out.error(row) = continuous_[i] ? std::remainder(e, 2 * std::numbers::pi) : e;
    out.velocity(row) = v(v_index_[i]);
  }
}

}  // namespace odilab::controller
