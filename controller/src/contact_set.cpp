#include "contact_set.hpp"

#include "friction_cone.hpp"
#include "odilab/core/error.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace odilab::controller::detail {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d s;
  s << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return s;
}

}  // namespace

void ContactSet::add(const core::RobotModel& model, const Contact& contact) {
  if (!model.floating_base()) {
    throw core::InvalidInput("contact", contact.frame, "contacts on a floating-base robot only");
  }
  const int frame = model.frame_index(contact.frame);
  if (contact.points.empty()) {
    throw core::InvalidInput("points", "none", "at least one contact point");
  }
  for (const Eigen::Vector3d& p : contact.points) {
    for (int i = 0; i < 3; ++i) {
      core::require_finite("points", p(i));
    }
  }
  const double norm = contact.normal.norm();
  if (!(norm > 0) || !std::isfinite(norm)) {
    throw core::InvalidInput("normal", core::format_number(norm) + " (norm)",
                             "a finite, nonzero vector");
  }
  core::require_positive("friction", contact.friction);
  if (contact.generators < 3) {
    throw core::InvalidInput("generators", std::to_string(contact.generators), ">= 3");
  }
  core::require_in_range("gamma", contact.gamma, 0.0, std::numeric_limits<double>::infinity());
  Entry entry{frame, contact.points, Eigen::Matrix3Xd(3, contact.generators), contact.gamma};
  friction_cone_edges(contact.normal / norm, contact.friction, entry.edges);
  generators_ += contact.generators * static_cast<int>(contact.points.size());
  points_ += static_cast<int>(contact.points.size());
  entries_.push_back(std::move(entry));
}

void ContactSet::resize(int nv) {
  jacobians_.setZero(6 * Eigen::Index{frames()}, nv);
  rhs_.setZero(6 * Eigen::Index{frames()});
  force_map_.setZero(nv, generators_);
  frame_jacobian_.setZero(6, nv);
  point_jacobian_.setZero(3, nv);
}

void ContactSet::evaluate(const core::RobotModel& model) {
  Eigen::Index column = 0;
  for (std::size_t c = 0; c < entries_.size(); ++c) {
    const Entry& entry = entries_[c];
    const auto row = static_cast<Eigen::Index>(6 * c);
    model.frame_jacobian(entry.frame, frame_jacobian_);
    jacobians_.middleRows<6>(row) = frame_jacobian_;
    // Xdd + gamma Xd = 0: J_c vdot = -(Jdot_c v + gamma J_c v).
    rhs_.segment<6>(row) = -(model.frame_jacobian_drift(entry.frame) +
                             entry.gamma * model.frame_velocity(entry.frame));
    const Eigen::Matrix3d R = model.frame_pose(entry.frame).linear();
    for (const Eigen::Vector3d& point : entry.points) {
      // Point p = o + R p_local: its linear Jacobian is J_lin - [R p_local]x J_ang; a force f at
      // p contributes J_p' f = J_p' G beta to the generalized forces (eqs. 1, 2).
      point_jacobian_ = frame_jacobian_.bottomRows<3>();
      point_jacobian_.noalias() -= skew(R * point) * frame_jacobian_.topRows<3>();
      const Eigen::Index count = entry.edges.cols();
      force_map_.middleCols(column, count).noalias() = point_jacobian_.transpose() * entry.edges;
      column += count;
    }
  }
}

void ContactSet::point_forces(const Eigen::VectorXd& beta, Eigen::VectorXd& forces) const {
  Eigen::Index column = 0, point = 0;
  for (const Entry& entry : entries_) {
    const Eigen::Index count = entry.edges.cols();
    for (std::size_t p = 0; p < entry.points.size(); ++p) {
      forces.segment<3>(3 * point).noalias() = entry.edges * beta.segment(column, count);  // eq. 2
      column += count;
      ++point;
    }
  }
}

}  // namespace odilab::controller::detail
