#include "odilab/controller/constraints/cartesian_box_constraint.hpp"

#include <cmath>

#include "constraint_support.hpp"
#include "odilab/core/error.hpp"
#include "point_kinematics.hpp"

namespace odilab::controller {

namespace {
constexpr const char* kAxisName[3] = {"x", "y", "z"};
}  // namespace

CartesianBoxConstraint::CartesianBoxConstraint(
    const core::RobotModel& model, std::string_view frame, const Eigen::Vector3d& lower,
    const Eigen::Vector3d& upper, std::string name,
    // NOLINTNEXTLINE(modernize-pass-by-value): moving an Eigen::Vector3d copies it anyway
    const Eigen::Vector3d& offset_in_frame)
    : Constraint(std::move(name)),
      frame_(model.frame_index(frame)),
      offset_(offset_in_frame),
      frame_jacobian_(6, model.nv()) {
  if (!offset_.allFinite()) {
    throw core::InvalidInput("offset",
                             "(" + core::format_number(offset_.x()) + ", " +
                                 core::format_number(offset_.y()) + ", " +
                                 core::format_number(offset_.z()) + ")",
                             "a finite point in the frame [m]");
  }
  for (int k = 0; k < 3; ++k) {
    const double lo = lower(k), hi = upper(k);
    const std::string side = std::string(kAxisName[k]) + ": [" + core::format_number(lo) + ", " +
                             core::format_number(hi) + "]";
    if (std::isnan(lo) || std::isnan(hi) || lo == INFINITY || hi == -INFINITY || !(lo < hi)) {
      throw core::InvalidInput("box", side,
                               "lower < upper on every axis (-inf lower or +inf upper: no row)");
    }
    // s = p_k >= lower_k and s = -p_k >= -upper_k.
    if (std::isfinite(lo)) {
      rows_.push_back({k, +1.0, lo});
    }
    if (std::isfinite(hi)) {
      rows_.push_back({k, -1.0, -hi});
    }
  }
}

std::string CartesianBoxConstraint::row_name(int i) const {
  const Row& row = rows_[detail::row_index(i, rows_.size())];
  return std::string(kAxisName[row.axis]) + (row.sign > 0 ? "_lower" : "_upper");
}

void CartesianBoxConstraint::evaluate(const core::RobotModel& model, double,
                                      std::span<RowEvaluation> rows) {
  detail::check_rows(rows, size(), model.nv());
  const Eigen::Isometry3d pose = model.frame_pose(frame_);
  const core::Vector6d V = model.frame_velocity(frame_);
  const core::Vector6d drift = model.frame_jacobian_drift(frame_);
  model.frame_jacobian(frame_, frame_jacobian_);
  const Eigen::Vector3d r = pose.linear() * offset_;  // p - o, world
  const Eigen::Vector3d p = pose.translation() + r;
  const Eigen::Vector3d pd = detail::point_velocity(V, r);
  const Eigen::Vector3d p_drift = detail::point_drift(drift, V, r);
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    const Row& row = rows_[i];
    RowEvaluation& out = rows[i];
    // s = sign p_k: J_s = sign (J_lin - [r]x J_ang)_k, Jdot_s v = sign drift_p,k.
    const Eigen::Vector3d axis = row.sign * Eigen::Vector3d::Unit(row.axis);
    out.value = row.sign * p(row.axis);
    out.rate = row.sign * pd(row.axis);
    out.jacobian.setZero();
    detail::add_directional_point_row(frame_jacobian_, r, axis, 1.0, out.jacobian);
    out.drift = row.sign * p_drift(row.axis);
    out.bound = {row.bound, 0.0, 0.0};
  }
}

}  // namespace odilab::controller
