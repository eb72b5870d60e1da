#include "odilab/controller/constraints/joint_position_constraint.hpp"

#include <cmath>
#include <limits>

#include "constraint_support.hpp"
#include "odilab/core/error.hpp"

namespace odilab::controller {

namespace {

const core::JointInfo* find_joint(const core::RobotModel& model, std::string_view name) {
  for (const core::JointInfo& joint : model.joints()) {
    if (joint.name == name) {
      return &joint;
    }
  }
  return nullptr;
}

std::string joint_list(const core::RobotModel& model) {
  std::string out = "a joint of the model (";
  for (std::size_t i = 0; i < model.joints().size(); ++i) {
    out += (i ? ", " : "") + model.joints()[i].name;
  }
  return out + ")";
}

}  // namespace

JointPositionConstraint::JointPositionConstraint(const core::RobotModel& model, double margin,
                                                 const std::vector<std::string>& joints,
                                                 std::string name)
    : Constraint(std::move(name)) {
  core::require_in_range("margin", margin, 0, std::numeric_limits<double>::infinity());
  std::vector<const core::JointInfo*> selected;
  if (joints.empty()) {
    for (const core::JointInfo& joint : model.joints()) {
      selected.push_back(&joint);
    }
  } else {
    for (const std::string& joint_name : joints) {
      const core::JointInfo* joint = find_joint(model, joint_name);
      if (joint == nullptr) {
        throw core::InvalidInput("joints", joint_name, joint_list(model));
      }
      for (const core::JointInfo* other : selected) {
        if (other == joint) {
          throw core::InvalidInput("joints", joint_name + " twice", "each joint once");
        }
      }
      selected.push_back(joint);
    }
  }
  for (const core::JointInfo* joint : selected) {
    const bool has_lower = std::isfinite(joint->lower);
    const bool has_upper = std::isfinite(joint->upper);
    if (has_lower && has_upper && !(2 * margin < joint->upper - joint->lower)) {
      throw core::InvalidInput("margin", core::format_number(margin),
                               "0 <= margin < half the range of joint " + joint->name + " (" +
                                   core::format_number(0.5 * (joint->upper - joint->lower)) + ")");
    }
    // eq. 5: q - q_min >= 0 (s = q) and q_max - q >= 0 (s = -q >= -q_max).
    if (has_lower) {
      rows_.push_back({joint->name, joint->q_index, joint->v_index, +1.0,
                       detail::fixed_bound(joint->lower + margin)});
    }
    if (has_upper) {
      rows_.push_back({joint->name, joint->q_index, joint->v_index, -1.0,
                       detail::fixed_bound(joint->upper - margin)});
    }
  }
}

void JointPositionConstraint::set_bounds(std::string_view joint, const BoundFunction& lower,
                                         const BoundFunction& upper) {
  bool found = false;
  for (const Row& row : rows_) {
    if (row.joint == joint) {
      found = true;
      if (row.sign > 0 && !lower) {
        throw core::InvalidInput("lower", "an empty function", "a bound function");
      }
      if (row.sign < 0 && !upper) {
        throw core::InvalidInput("upper", "an empty function", "a bound function");
      }
    }
  }
  if (!found) {
    throw core::InvalidInput("joint", std::string(joint),
                             "a joint with finite position limits in constraint " + name());
  }
  for (Row& row : rows_) {
    if (row.joint == joint) {
      row.bound = row.sign > 0 ? lower : upper;
    }
  }
}

std::string JointPositionConstraint::row_name(int i) const {
  const Row& row = rows_[detail::row_index(i, rows_.size())];
  return detail::row_name_part(row.joint) + (row.sign > 0 ? "_lower" : "_upper");
}

void JointPositionConstraint::evaluate(const core::RobotModel& model, double t_s,
                                       std::span<RowEvaluation> rows) {
  detail::check_rows(rows, size(), model.nv());
  const Eigen::VectorXd& q = model.q();
  const Eigen::VectorXd& v = model.v();
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    const Row& row = rows_[i];
    RowEvaluation& out = rows[i];
    // eq. 5: s = sign q_j, sdot = sign qd_j, J_s = sign e_j', Jdot_s v = 0.
    out.value = row.sign * q(row.q_index);
    out.rate = row.sign * v(row.v_index);
    out.jacobian.setZero();
    out.jacobian(row.v_index) = row.sign;
    out.drift = 0;
    // The bound functions give q_min(t) and q_max(t); the upper row bounds -q by -q_max.
    const BoundSignal limit = row.bound(t_s);
    out.bound = {row.sign * limit.value, row.sign * limit.rate, row.sign * limit.acceleration};
  }
}

}  // namespace odilab::controller
