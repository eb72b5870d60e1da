#pragma once

/// @file
/// Field of view (eq. 9): a point p (fixed on a target frame, or in the world) kept inside the
/// cone of half-angle theta around the axis a of a camera frame with apex at the camera
/// origin c: s = a' (p - c) / |p - c| >= cos(theta) (one position row, "fov"). Jacobian and
/// drift by the chain rule (docs/constraints.md); when p is within 1e-9 m of c the direction
/// is undefined and the row reports s = 1 with a zero Jacobian and drift.

#include "odilab/controller/constraint.hpp"

namespace odilab::controller {

class FieldOfViewConstraint final : public Constraint {
 public:
  /// target_frame empty: `point` is a fixed world point; otherwise it is in target_frame.
  /// axis_in_camera: unit after normalisation (finite, non-zero; InvalidInput "axis");
  /// half_angle in (0, pi/2] rad (InvalidInput "half_angle" otherwise); point finite
  /// ("point"); unknown frames: "frame".
  FieldOfViewConstraint(const core::RobotModel& model, std::string_view camera_frame,
                        const Eigen::Vector3d& axis_in_camera, double half_angle_rad,
                        std::string_view target_frame, const Eigen::Vector3d& point,
                        std::string name = "field_of_view");

  RowKind kind() const noexcept override { return RowKind::kPosition; }
  int size() const noexcept override { return 1; }
  std::string row_name(int) const override { return "fov"; }
  void evaluate(const core::RobotModel& model, double t_s, std::span<RowEvaluation> rows) override;

 private:
  int camera_frame_, target_frame_;  ///< target_frame_ -1: world point
  Eigen::Vector3d axis_, point_;
  double cos_half_angle_;
  core::Matrix6Xd camera_jacobian_, target_jacobian_;
};

}  // namespace odilab::controller
