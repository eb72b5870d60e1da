#pragma once

/// @file
/// The task interface of the task-space controller. A task of dimension m gives, at the
/// model's current state, its Jacobian J (m x nv), drift Jdot v and error e; the controller
/// asks for the acceleration of the PD law (eq. 12)
///
///     xdd* = Kp e + Kd edot,   edot = -J v   (set-point tasks)
///
/// and adds weight * |J vdot + Jdot v - xdd*|^2 to the cost (eq. 14).

#include "odilab/core/robot_model.hpp"

#include <Eigen/Core>
#include <string>

namespace odilab::controller {

/// Weight, stiffness and damping of a task.
struct TaskGains {
  double weight = 1.0;      ///< [-], finite, >= 0 (soft priority)
  double stiffness = 10.0;  ///< Kp [1/s^2], finite, >= 0
  /// Kd [1/s], finite, >= 0; negative (default): critical damping 2 sqrt(Kp).
  double damping = -1.0;
};

/// One task at the current state (buffers sized by the controller to dimension()).
struct TaskEvaluation {
  Eigen::MatrixXd jacobian;  ///< J, m x nv
  Eigen::VectorXd drift;     ///< Jdot v, m
  Eigen::VectorXd error;     ///< e = target - x, m (orientation: rotation vector, world)
  Eigen::VectorXd velocity;  ///< xd = J v, m

  /// Sizes the buffers for a task of dimension m on a model with nv velocities.
  void resize(int m, int nv);
};

/// A set-point task.
class Task {
 public:
  /// Throws core::InvalidInput naming "weight", "stiffness" or "damping" when out of range.
  Task(std::string name, const TaskGains& gains);
  virtual ~Task() = default;
  Task(const Task&) = delete;
  Task& operator=(const Task&) = delete;

  const std::string& name() const noexcept { return name_; }
  virtual int dimension() const noexcept = 0;
  /// Fills `out` at the model's current state. Must not allocate.
  virtual void evaluate(const core::RobotModel& model, TaskEvaluation& out) const = 0;

  double weight() const noexcept { return weight_; }
  double stiffness() const noexcept { return stiffness_; }
  /// Kd in use (critical damping resolved).
  double damping() const noexcept { return damping_; }
  /// Changes the gains (validated as in the constructor).
  void set_gains(const TaskGains& gains);

 private:
  std::string name_;
  double weight_ = 1, stiffness_ = 0, damping_ = 0;
};

}  // namespace odilab::controller
