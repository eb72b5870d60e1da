#pragma once

/// @file
/// The paper's velocity constraint: the relative velocity of two links (or a link and an
/// obstacle) along their distance normal bounded from below, ddot = n' (v_pb - v_pa) >= v(t)
/// (v < 0: the largest approach speed), a velocity row per shape pair (eq. 23 makes it
/// ddot_dot + gamma (ddot - v) >= v'(t)).

#include "odilab/controller/constraint.hpp"
#include "odilab/controller/geometry/shape_distance.hpp"

#include <memory>

namespace odilab::controller {

namespace detail {
class DistancePairs;
}  // namespace detail

/// Row i: value d (the signed distance), rate ddot (the bounded quantity), Jacobian and drift
/// of ddot exactly as CollisionConstraint's rows (same row names).
class RelativeVelocityConstraint final : public Constraint {
 public:
  /// Same pairs and errors as CollisionConstraint ("bound" for an empty function); `bound` is
  /// v(t) [m/s].
  RelativeVelocityConstraint(const core::RobotModel& model, std::string_view link_a,
                             std::string_view link_b, BoundFunction bound, std::string name,
                             const MeshResolver& mesh_resolver = {});
  RelativeVelocityConstraint(const core::RobotModel& model, std::string_view link_a,
                             const core::CollisionShape& obstacle, BoundFunction bound,
                             std::string name, const MeshResolver& mesh_resolver = {});
  ~RelativeVelocityConstraint() override;
  RelativeVelocityConstraint(const RelativeVelocityConstraint&) = delete;
  RelativeVelocityConstraint& operator=(const RelativeVelocityConstraint&) = delete;

  RowKind kind() const noexcept override { return RowKind::kVelocity; }
  int size() const noexcept override;
  std::string row_name(int i) const override;
  void evaluate(const core::RobotModel& model, double t_s, std::span<RowEvaluation> rows) override;
  const ShapeDistance& last_distance(int i) const;

 private:
  std::unique_ptr<detail::DistancePairs> pairs_;
  BoundFunction bound_;
};

}  // namespace odilab::controller
