#include "odilab/controller/constraints/field_of_view_constraint.hpp"

#include <cmath>
#include <numbers>

#include "constraint_support.hpp"
#include "odilab/core/error.hpp"
#include "point_kinematics.hpp"

namespace odilab::controller {

namespace {

std::string vector_text(const Eigen::Vector3d& x) {
  return "(" + core::format_number(x.x()) + ", " + core::format_number(x.y()) + ", " +
         core::format_number(x.z()) + ")";
}

/// Below this distance [m] between the camera origin and the target the direction u/|u| is
/// undefined; the row then reports the target on the axis, with a zero Jacobian.
constexpr double kMinDistance = 1e-9;

}  // namespace

FieldOfViewConstraint::FieldOfViewConstraint(const core::RobotModel& model,
                                             std::string_view camera_frame,
                                             const Eigen::Vector3d& axis_in_camera,
                                             double half_angle_rad, std::string_view target_frame,
                                             const Eigen::Vector3d& point, std::string name)
    : Constraint(std::move(name)),
      camera_frame_(model.frame_index(camera_frame)),
      target_frame_(target_frame.empty() ? -1 : model.frame_index(target_frame)),
      camera_jacobian_(6, model.nv()),
      target_jacobian_(6, model.nv()) {
  if (!axis_in_camera.allFinite() || !(axis_in_camera.norm() > 0)) {
    throw core::InvalidInput("axis", vector_text(axis_in_camera),
                             "a finite non-zero vector in the camera frame");
  }
  if (!(std::isfinite(half_angle_rad) && half_angle_rad > 0 &&
        half_angle_rad <= std::numbers::pi / 2)) {
    throw core::InvalidInput("half_angle", core::format_number(half_angle_rad),
                             "0 < half_angle <= pi/2 rad");
  }
  if (!point.allFinite()) {
    throw core::InvalidInput("point", vector_text(point), "a finite point [m]");
  }
  axis_ = axis_in_camera.normalized();
  point_ = point;
  cos_half_angle_ = std::cos(half_angle_rad);
}

void FieldOfViewConstraint::evaluate(const core::RobotModel& model, double,
                                     std::span<RowEvaluation> rows) {
  detail::check_rows(rows, size(), model.nv());
  RowEvaluation& out = rows[0];
  out.bound = {cos_half_angle_, 0.0, 0.0};  // eq. 9: s >= cos(theta)

  // Camera: origin c, axis a = R_c a_c, angular velocity omega, its drift terms.
  const Eigen::Isometry3d camera = model.frame_pose(camera_frame_);
  const core::Vector6d Vc = model.frame_velocity(camera_frame_);
  const core::Vector6d drift_c = model.frame_jacobian_drift(camera_frame_);
  model.frame_jacobian(camera_frame_, camera_jacobian_);
  const Eigen::Vector3d a = camera.linear() * axis_;
  const Eigen::Vector3d omega = Vc.head<3>();

  // Target point p, its velocity and acceleration drift (zero for a world point).
  Eigen::Vector3d p = point_, pd = Eigen::Vector3d::Zero(), p_drift = Eigen::Vector3d::Zero();
  Eigen::Vector3d r_target = Eigen::Vector3d::Zero();
  if (target_frame_ >= 0) {
    const Eigen::Isometry3d target = model.frame_pose(target_frame_);
    const core::Vector6d Vt = model.frame_velocity(target_frame_);
    const core::Vector6d drift_t = model.frame_jacobian_drift(target_frame_);
    model.frame_jacobian(target_frame_, target_jacobian_);
    r_target = target.linear() * point_;
    p = target.translation() + r_target;
    pd = detail::point_velocity(Vt, r_target);
    p_drift = detail::point_drift(drift_t, Vt, r_target);
  }

  // u = p - c, rho = |u|, uh = u / rho, P = I - uh uh'.
  const Eigen::Vector3d u = p - camera.translation();
  const double rho = u.norm();
  if (!(rho > kMinDistance)) {
    out.value = 1;
    out.rate = 0;
    out.jacobian.setZero();
    out.drift = 0;
    return;
  }
  const Eigen::Vector3d uh = u / rho;
  // eq. 9: s = a' uh.
  const double s = a.dot(uh);
  out.value = s;

  // w = udot = v_p - v_c; uh_dot = P w / rho; a_dot = omega x a.
  const Eigen::Vector3d w = pd - Vc.tail<3>();
  const Eigen::Vector3d Pw = w - uh * uh.dot(w);
  const Eigen::Vector3d uh_dot = Pw / rho;
  const Eigen::Vector3d a_dot = omega.cross(a);
  const Eigen::Vector3d Pa = a - uh * s;  // P a
  // sdot = a_dot' uh + a' uh_dot = (a x uh)' omega + (P a)' w / rho.
  out.rate = a_dot.dot(uh) + a.dot(uh_dot);

  // J_s = (a x uh)' J_c,ang + (P a)' (J_p - J_c,lin) / rho, with J_p = J_t,lin - [r]x J_t,ang.
  const Eigen::Vector3d a_cross_uh = a.cross(uh);
  out.jacobian.noalias() = a_cross_uh.transpose() * camera_jacobian_.topRows<3>();
  out.jacobian.noalias() -= (Pa.transpose() / rho) * camera_jacobian_.bottomRows<3>();
  if (target_frame_ >= 0) {
    detail::add_directional_point_row(target_jacobian_, r_target, Pa, 1.0 / rho, out.jacobian);
  }

  // sddot = a_dd' uh + 2 a_dot' uh_dot + a' uh_dd with
  //   a_dd  = alpha x a + omega x (omega x a),
  //   uh_dd = P wdot / rho - 2 uh_dot (uh' w) / rho - uh |P w|^2 / rho^2,
  //   wdot  = (J_p - J_c,lin) vdot + drift_p - drift_c,lin,  alpha = J_c,ang vdot + drift_c,ang.
  // The vdot parts are J_s vdot; the rest is the drift:
  const Eigen::Vector3d wdot_drift = p_drift - drift_c.tail<3>();
  out.drift = a_cross_uh.dot(drift_c.head<3>()) + omega.cross(a_dot).dot(uh) +
              2 * a_dot.dot(uh_dot) + Pa.dot(wdot_drift) / rho -
              2 * a.dot(uh_dot) * uh.dot(w) / rho - s * Pw.squaredNorm() / (rho * rho);
}

}  // namespace odilab::controller
