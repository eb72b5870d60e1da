#include "odilab/controller/constraints/relative_velocity_constraint.hpp"

#include "distance_pairs.hpp"
#include "odilab/core/error.hpp"

namespace odilab::controller {

RelativeVelocityConstraint::RelativeVelocityConstraint(const core::RobotModel& model,
                                                       std::string_view link_a,
                                                       std::string_view link_b, BoundFunction bound,
                                                       std::string name,
                                                       const MeshResolver& mesh_resolver)
    : Constraint(std::move(name)),
      pairs_(std::make_unique<detail::DistancePairs>(model, link_a, link_b, mesh_resolver)),
      bound_(std::move(bound)) {
  if (!bound_) {
    throw core::InvalidInput("bound", "an empty function", "a bound function");
  }
}

RelativeVelocityConstraint::RelativeVelocityConstraint(const core::RobotModel& model,
                                                       std::string_view link_a,
                                                       const core::CollisionShape& obstacle,
                                                       BoundFunction bound, std::string name,
                                                       const MeshResolver& mesh_resolver)
    : Constraint(std::move(name)),
      pairs_(std::make_unique<detail::DistancePairs>(model, link_a, obstacle, mesh_resolver)),
      bound_(std::move(bound)) {
  if (!bound_) {
    throw core::InvalidInput("bound", "an empty function", "a bound function");
  }
}

RelativeVelocityConstraint::~RelativeVelocityConstraint() = default;

int RelativeVelocityConstraint::size() const noexcept {
  return pairs_->size();
}

std::string RelativeVelocityConstraint::row_name(int i) const {
  return pairs_->row_name(i);
}

void RelativeVelocityConstraint::evaluate(const core::RobotModel& model, double t_s,
                                          std::span<RowEvaluation> rows) {
  // The paper's velocity constraint: s = d, the bounded quantity sdot = ddot = n' (v_pb - v_pa)
  // >= v(t); its rate dddot = J_d vdot + drift carries the normal-rotation and sliding terms
  // of the collision rows (distance_pairs.hpp).
  pairs_->evaluate(model, rows);
  const BoundSignal bound = bound_(t_s);
  for (int i = 0; i < size(); ++i) {
    rows[std::size_t(i)].bound = bound;
  }
}

const ShapeDistance& RelativeVelocityConstraint::last_distance(int i) const {
  return pairs_->last_distance(i);
}

}  // namespace odilab::controller
