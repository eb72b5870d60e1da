#pragma once

/// @file
/// A point of a frame kept in an axis-aligned box of the world: lower_k <= p_k <= upper_k,
/// a position row per finite side ("x_lower": s = p_x >= lower_x, "x_upper": s = -p_x >=
/// -upper_x, ...), with p = o + R offset fixed on the frame: J_s = +-(J_lin - [r]x J_ang)_k,
/// drift +-(drift_lin + drift_ang x r + omega x (omega x r))_k, r = R offset.

#include "odilab/controller/constraint.hpp"

#include <vector>

namespace odilab::controller {

class CartesianBoxConstraint final : public Constraint {
 public:
  /// lower < upper per axis (a -inf lower or +inf upper side gives no row; InvalidInput "box"
  /// otherwise, NaN included); "frame" for an unknown frame, "offset" for a non-finite one.
  CartesianBoxConstraint(const core::RobotModel& model, std::string_view frame,
                         const Eigen::Vector3d& lower, const Eigen::Vector3d& upper,
                         std::string name,
                         const Eigen::Vector3d& offset_in_frame = Eigen::Vector3d::Zero());

  RowKind kind() const noexcept override { return RowKind::kPosition; }
  int size() const noexcept override { return static_cast<int>(rows_.size()); }
  std::string row_name(int i) const override;
  void evaluate(const core::RobotModel& model, double t_s, std::span<RowEvaluation> rows) override;

 private:
  struct Row {
    int axis;
    double sign;  ///< +1: s = p_k >= lower_k; -1: s = -p_k >= -upper_k
    double bound;
  };
  int frame_;
  Eigen::Vector3d offset_;
  std::vector<Row> rows_;
  core::Matrix6Xd frame_jacobian_;
};

}  // namespace odilab::controller
