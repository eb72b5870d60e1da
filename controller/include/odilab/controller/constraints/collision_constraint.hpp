#pragma once

/// @file
/// Collision avoidance (eq. 8): d(q) - delta_min(t) >= 0 for every pair of collision shapes of
/// two links, or of a link and a fixed obstacle, one position row per shape pair. d is the
/// signed distance of controller/geometry/shape_distance.hpp with witness points p_a, p_b and
/// unit normal n (from a to b); the row's Jacobian is n' (J_pb - J_pa) with J_p the linear
/// Jacobian of the witness point fixed on its link, and its drift n' (a_pb - a_pa)_drift plus
/// the terms of the normal's rotation and of the witness points' sliding: exact for sphere and
/// capsule pairs and for separated boxes, cylinders and convex hulls away from feature changes
/// (docs/constraints.md derives them and lists what is approximate).

#include "odilab/controller/constraint.hpp"
#include "odilab/controller/geometry/shape_distance.hpp"

#include <memory>

namespace odilab::controller {

namespace detail {
class DistancePairs;
}  // namespace detail

/// The shapes of a pair side: a link of the model (all its collision shapes) or an obstacle.
/// Rows "LINKA.i-LINKB.j" (i, j: the shape's index among its link's shapes in file order) or
/// "LINKA.i-obstacle". The bound delta_min(t) is the same for every row.
class CollisionConstraint final : public Constraint {
 public:
  /// Every shape of link_a against every shape of link_b (InvalidInput "link" for a link
  /// without collision shapes or unknown, "links" when link_a == link_b, "delta_min" for an
  /// empty function; CollisionGeometry's "collision shape" errors pass through).
  CollisionConstraint(const core::RobotModel& model, std::string_view link_a,
                      std::string_view link_b, BoundFunction delta_min, std::string name,
                      const MeshResolver& mesh_resolver = {});
  /// Every shape of link_a against a fixed obstacle (its `placement` is its pose in the world;
  /// `frame` and `link` are ignored).
  CollisionConstraint(const core::RobotModel& model, std::string_view link_a,
                      const core::CollisionShape& obstacle, BoundFunction delta_min,
                      std::string name, const MeshResolver& mesh_resolver = {});
  ~CollisionConstraint() override;
  CollisionConstraint(const CollisionConstraint&) = delete;
  CollisionConstraint& operator=(const CollisionConstraint&) = delete;

  RowKind kind() const noexcept override { return RowKind::kPosition; }
  int size() const noexcept override;
  std::string row_name(int i) const override;
  /// No allocation for sphere and capsule pairs (FCL, used for the other shapes, may allocate
  /// inside its queries).
  void evaluate(const core::RobotModel& model, double t_s, std::span<RowEvaluation> rows) override;

  /// Distance query of row i at the last evaluate().
  const ShapeDistance& last_distance(int i) const;

 private:
  std::unique_ptr<detail::DistancePairs> pairs_;  ///< geometries, frames, pairs, buffers
  BoundFunction delta_min_;
};

}  // namespace odilab::controller
