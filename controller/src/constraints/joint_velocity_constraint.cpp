#include "odilab/controller/constraints/joint_velocity_constraint.hpp"

#include <cmath>

#include "constraint_support.hpp"
#include "odilab/core/error.hpp"

namespace odilab::controller {

JointVelocityConstraint::JointVelocityConstraint(const core::RobotModel& model, double scale,
                                                 const std::vector<std::string>& joints,
                                                 std::string name)
    : Constraint(std::move(name)) {
  if (!(std::isfinite(scale) && scale > 0 && scale <= 1)) {
    throw core::InvalidInput("scale", core::format_number(scale), "0 < scale <= 1");
  }
  std::vector<const core::JointInfo*> selected;
  if (joints.empty()) {
    for (const core::JointInfo& joint : model.joints()) {
      selected.push_back(&joint);
    }
  } else {
    for (const std::string& joint_name : joints) {
      const core::JointInfo* joint = nullptr;
      for (const core::JointInfo& candidate : model.joints()) {
        if (candidate.name == joint_name) {
          joint = &candidate;
        }
      }
      if (joint == nullptr) {
        std::string allowed = "a joint of the model (";
        for (std::size_t i = 0; i < model.joints().size(); ++i) {
          allowed += (i ? ", " : "") + model.joints()[i].name;
        }
        throw core::InvalidInput("joints", joint_name, allowed + ")");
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
    if (!std::isfinite(joint->velocity_limit)) {
      continue;  // no limit: no rows
    }
    const double limit = scale * joint->velocity_limit;
    // eq. 6: qd + vmax >= 0 (s = q, sdot = qd >= -vmax) and vmax - qd >= 0 (s = -q).
    rows_.push_back({joint->name, joint->v_index, +1.0, limit});
    rows_.push_back({joint->name, joint->v_index, -1.0, limit});
  }
}

std::string JointVelocityConstraint::row_name(int i) const {
  const Row& row = rows_[detail::row_index(i, rows_.size())];
  return detail::row_name_part(row.joint) + (row.sign > 0 ? "_lower" : "_upper");
}

void JointVelocityConstraint::evaluate(const core::RobotModel& model, double,
                                       std::span<RowEvaluation> rows) {
  detail::check_rows(rows, size(), model.nv());
  const Eigen::VectorXd& q = model.q();
  const Eigen::VectorXd& v = model.v();
  const int offset = model.nq() - model.nv();  // q_index = v_index + 1 past a floating base
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    const Row& row = rows_[i];
    RowEvaluation& out = rows[i];
    // A velocity row (eq. 6 through eq. 23): s = sign q_j, bounded quantity sdot = sign qd_j,
    // J_s = sign e_j', Jdot_s v = 0 (sddot = sign qdd_j).
    out.value = row.sign * q(row.v_index + offset);
    out.rate = row.sign * v(row.v_index);
    out.jacobian.setZero();
    out.jacobian(row.v_index) = row.sign;
    out.drift = 0;
    out.bound = {-row.limit, 0.0, 0.0};
  }
}

}  // namespace odilab::controller
