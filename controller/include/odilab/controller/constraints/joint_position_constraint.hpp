#pragma once

/// @file
/// Joint position bounds (eq. 5): q_j - q_min_j(t) >= 0 and q_max_j(t) - q_j >= 0, two position
/// rows per joint with finite limits (rows "JOINT_lower", "JOINT_upper"): s = q_j >= q_min_j(t)
/// and s = -q_j >= -q_max_j(t), J_s = +-e_j', no drift. Reads model.q() and model.v().

#include "odilab/controller/constraint.hpp"

#include <vector>

namespace odilab::controller {

class JointPositionConstraint final : public Constraint {
 public:
  /// Bounds from the model's joint limits shrunk by `margin` [rad or m] (>= 0, finite, less
  /// than half the range; InvalidInput "margin" otherwise). Joints without finite limits get
  /// no rows (a joint with one finite limit gets one). `joints`: names to constrain, each once
  /// (InvalidInput "joints" for an unknown or repeated name); empty: every joint.
  JointPositionConstraint(const core::RobotModel& model, double margin = 0,
                          const std::vector<std::string>& joints = {},
                          std::string name = "joint_position");
  /// Time-varying bounds of one joint (replaces the fixed ones): `lower` gives q_min(t), `upper`
  /// q_max(t) with their rates (the upper row's bound is their negative). InvalidInput "joint"
  /// when the joint has no rows, "lower" or "upper" for an empty function its rows need.
  void set_bounds(std::string_view joint, const BoundFunction& lower, const BoundFunction& upper);

  RowKind kind() const noexcept override { return RowKind::kPosition; }
  int size() const noexcept override { return static_cast<int>(rows_.size()); }
  std::string row_name(int i) const override;
  void evaluate(const core::RobotModel& model, double t_s, std::span<RowEvaluation> rows) override;

 private:
  struct Row {
    std::string joint;
    int q_index, v_index;
    double sign;  ///< +1: lower bound row (s = q), -1: upper bound row (s = -q)
    BoundFunction bound;
  };
  std::vector<Row> rows_;
};

}  // namespace odilab::controller
