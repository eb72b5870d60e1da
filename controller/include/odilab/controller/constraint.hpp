#pragma once

/// @file
/// The constraint interface of the task-space controller: a constraint is a stack of scalar
/// rows, each a quantity s(q) (a joint angle, a distance, a CoM offset from a polygon edge...)
/// bounded from below, s >= bound(t) (position rows, the margin h = s - bound turned into an
/// ODI by a formulation) or sdot >= bound(t) (velocity rows, eq. 23). Upper bounds are written
/// as lower bounds of -s. Each row gives its value, rate, Jacobian and drift at the model's
/// current state, which the controller turns into the QP row (eq. 10)
///
///     J_s vdot >= hdd_min + bound''(t) - Jdot_s v     (position rows)
///     J_s vdot >= hdd_min + bound'(t)  - Jdot_s v     (velocity rows)
///
/// with hdd_min from the row's formulation (analysis::RowBound).

#include "odilab/core/robot_model.hpp"

#include <Eigen/Core>
#include <functional>
#include <span>
#include <string>

namespace odilab::controller {

/// A bound and its first two time derivatives at one time.
struct BoundSignal {
  double value = 0;         ///< [m, rad] (position rows) or [m/s, rad/s] (velocity rows)
  double rate = 0;          ///< d value / dt
  double acceleration = 0;  ///< d^2 value / dt^2
};

/// A time-varying bound, called once per tick and row (must not allocate).
using BoundFunction = std::function<BoundSignal(double t_s)>;

/// A bound that does not move.
BoundFunction constant_bound(double value);

/// What a row bounds.
enum class RowKind {
  kPosition,  ///< s >= bound(t), via a second-order formulation (adaptive ODI, damper, ...)
  kVelocity,  ///< sdot >= bound(t), via the first-order velocity ODI (eq. 23)
};

/// One scalar row at the current model state.
struct RowEvaluation {
  double value = 0;             ///< s [m or rad]
  double rate = 0;              ///< sdot = J_s v
  Eigen::RowVectorXd jacobian;  ///< J_s, 1 x nv (sized by the controller before evaluate())
  double drift = 0;             ///< Jdot_s v: sddot = J_s vdot + drift
  BoundSignal bound;            ///< the lower bound at this tick
};

/// A stack of scalar rows of one kind. Implementations are built for one RobotModel (frame
/// indices, joint indices) and evaluated against it every tick.
class Constraint {
 public:
  explicit Constraint(std::string name) : name_(std::move(name)) {}
  virtual ~Constraint() = default;
  Constraint(const Constraint&) = delete;
  Constraint& operator=(const Constraint&) = delete;

  /// Name given at construction (used in CSV headers and messages).
  const std::string& name() const noexcept { return name_; }
  virtual RowKind kind() const noexcept = 0;
  /// Number of rows (fixed at construction).
  virtual int size() const noexcept = 0;
  /// Name of row i (e.g. "joint3_lower"), no commas or spaces.
  virtual std::string row_name(int i) const = 0;
  /// Fills rows[0 .. size()) at the model's current state (set_state() done) and time t. Each
  /// jacobian is already sized 1 x nv. Must not allocate.
  virtual void evaluate(const core::RobotModel& model, double t_s,
                        std::span<RowEvaluation> rows) = 0;

 private:
  std::string name_;
};

}  // namespace odilab::controller
