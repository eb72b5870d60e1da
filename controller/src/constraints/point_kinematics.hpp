#pragma once

/// @file
/// Kinematics of a point fixed on a frame, and of a scalar row n' p along a world direction,
/// from the frame's spatial Jacobian, velocity and drift (core::RobotModel conventions:
/// [angular; linear], world frame, linear part at the frame origin o). With r = p - o:
///
///     v_p      = v_o + omega x r                       J_p = J_lin - [r]x J_ang
///     a_p      = J_p vdot + drift_p,   drift_p = drift_lin + drift_ang x r + omega x (omega x r)
///
/// and along a direction n: n' J_p = n' J_lin + (r x n)' J_ang (n' (r x w) = (n x r)' w).
/// Header only, private to the constraints; nothing here allocates.

#include "odilab/core/robot_model.hpp"

#include <Eigen/Core>

namespace odilab::controller::detail {

/// The skew matrix [r]x (r x w = [r]x w).
inline Eigen::Matrix3d skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d S;
  S << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return S;
}

/// Velocity of the point p = o + r fixed on a frame with spatial velocity V = [omega; v_o].
inline Eigen::Vector3d point_velocity(const core::Vector6d& V, const Eigen::Vector3d& r) {
  return V.tail<3>() + V.head<3>().cross(r);
}

/// Jdot_p v of the point p = o + r fixed on a frame: its acceleration is J_p vdot + this.
inline Eigen::Vector3d point_drift(const core::Vector6d& drift, const core::Vector6d& V,
                                   const Eigen::Vector3d& r) {
  const Eigen::Vector3d omega = V.head<3>();
  return drift.tail<3>() + drift.head<3>().cross(r) + omega.cross(omega.cross(r));
}

/// J_p = J_lin - [r]x J_ang (3 x nv) into `Jp`.
inline void point_jacobian(const core::Matrix6Xd& J, const Eigen::Vector3d& r,
                           Eigen::Ref<core::Matrix3Xd> Jp) {
  Jp.noalias() = J.bottomRows<3>();
  Jp.noalias() -= skew(r) * J.topRows<3>();
}

/// row += scale * n' J_p = scale * (n' J_lin + (r x n)' J_ang), for a 1 x nv row.
template <typename Row>
void add_directional_point_row(const core::Matrix6Xd& J, const Eigen::Vector3d& r,
                               const Eigen::Vector3d& n, double scale, Row&& row) {
  const Eigen::Vector3d m = r.cross(n);
  row.noalias() += (scale * n.transpose()) * J.bottomRows<3>();
  row.noalias() += (scale * m.transpose()) * J.topRows<3>();
}

}  // namespace odilab::controller::detail
