#pragma once

/// @file
/// Centre of mass in a convex support polygon (eq. 7): for each edge (p_i, p_i+1) of a
/// counter-clockwise polygon in the world xy plane, the inward normal n_i gives the position
/// row n_i' (c_xy - p_i) - margin(t) >= 0 (rows "edge0", "edge1", ...): s_i = n_i' (c_xy - p_i),
/// J_s = n_i' Jc_xy, drift n_i' (Jcdot v)_xy; the bound margin(t) is the same for every edge.

#include "odilab/controller/constraint.hpp"

#include <vector>

namespace odilab::controller {

class ComPolygonConstraint final : public Constraint {
 public:
  /// vertices: >= 3, finite, strictly convex, counter-clockwise: every vertex strictly left of
  /// every edge it is not on (InvalidInput "polygon" otherwise: clockwise, non-convex,
  /// collinear, repeated vertices, a polygon winding twice). margin: the distance kept inside
  /// each edge [m] (InvalidInput "margin" for an empty function).
  ComPolygonConstraint(const core::RobotModel& model, std::vector<Eigen::Vector2d> vertices,
                       BoundFunction margin, std::string name = "com_polygon");
  /// Replaces the polygon (same number of vertices, same checks; InvalidInput "polygon"), e.g.
  /// when the support changes.
  void set_polygon(std::vector<Eigen::Vector2d> vertices);

  RowKind kind() const noexcept override { return RowKind::kPosition; }
  int size() const noexcept override { return static_cast<int>(vertices_.size()); }
  std::string row_name(int i) const override;
  void evaluate(const core::RobotModel& model, double t_s, std::span<RowEvaluation> rows) override;

 private:
  std::vector<Eigen::Vector2d> vertices_;
  BoundFunction margin_;
  core::Matrix3Xd com_jacobian_;
};

}  // namespace odilab::controller
