#pragma once

/// @file
/// Joint velocity bounds (eq. 6): qd_j + vmax_j >= 0 and vmax_j - qd_j >= 0, velocity rows
/// (the velocity ODI of eq. 23), two per joint with a finite velocity limit ("JOINT_lower":
/// s = q_j, sdot = qd_j >= -vmax_j; "JOINT_upper": s = -q_j, sdot = -qd_j >= -vmax_j). Value s,
/// rate sdot (the bounded quantity), J_s = +-e_j', no drift.

#include "odilab/controller/constraint.hpp"

#include <vector>

namespace odilab::controller {

class JointVelocityConstraint final : public Constraint {
 public:
  /// Limits: the model's velocity limits times `scale` (finite, in (0, 1]; InvalidInput
  /// "scale" otherwise). `joints`: names, each once (InvalidInput "joints" for an unknown or
  /// repeated name; a named joint without a finite limit gets no rows); empty: every joint.
  JointVelocityConstraint(const core::RobotModel& model, double scale = 1.0,
                          const std::vector<std::string>& joints = {},
                          std::string name = "joint_velocity");

  RowKind kind() const noexcept override { return RowKind::kVelocity; }
  int size() const noexcept override { return static_cast<int>(rows_.size()); }
  std::string row_name(int i) const override;
  void evaluate(const core::RobotModel& model, double t_s, std::span<RowEvaluation> rows) override;

 private:
  struct Row {
    std::string joint;
    int v_index;
    double sign;   ///< +1: s = qd >= -vmax; -1: s = -qd >= -vmax
    double limit;  ///< vmax [rad/s or m/s]
  };
  std::vector<Row> rows_;
};

}  // namespace odilab::controller
