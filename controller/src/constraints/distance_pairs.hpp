#pragma once

/// @file
/// The shape pairs of a distance constraint (collision, eq. 8, and relative velocity) and the
/// kinematics of their signed distance d(q): value d, rate ddot = J_d v, Jacobian J_d and drift
/// Jdot_d v with dddot = J_d vdot + Jdot_d v. Private to the controller library; defined in
/// collision_constraint.cpp, used by both constraints. docs/constraints.md derives the formulas.
///
/// Each side of a pair is written as a core point x on a core (sphere: its centre; capsule: a
/// point of its segment; cylinder side: a point of its axis; box, cylinder cap or rim, convex
/// hull: the witness point itself) swept by a radius r, so that d = |x_b - x_a| - r_a - r_b
/// with n = (x_b - x_a) / D, D = |x_b - x_a|. The core point slides on a feature of the core
/// with k = 0, 1 or 2 parameters z (a segment, an edge, a face, a rim circle). By the envelope
/// theorem ddot = n' (v_xb - v_xa) with x fixed on its link, and
///
///     dddot = f_tt - f_zt' f_zz^-1 f_zt,  f_tt = n' (a_xb - a_xa) + |P (v_xb - v_xa)|^2 / D
///
/// (P = I - n n'; f_zz and f_zt the second derivatives of |x_b(z) - x_a(z)| in z and in z and
/// time), exact while the feature does not change and f_zz is regular.

#include "odilab/controller/constraint.hpp"
#include "odilab/controller/geometry/shape_distance.hpp"
#include "odilab/core/robot_model.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace odilab::controller::detail {

class DistancePairs {
 public:
  /// Every shape of link_a against every shape of link_b. InvalidInput "link" for an unknown
  /// link or one without collision shapes, "links" when link_a == link_b; CollisionGeometry's
  /// errors ("collision shape") pass through.
  DistancePairs(const core::RobotModel& model, std::string_view link_a, std::string_view link_b,
                const MeshResolver& mesh_resolver);
  /// Every shape of link_a against a fixed obstacle (placement: its pose in the world).
  DistancePairs(const core::RobotModel& model, std::string_view link_a,
                const core::CollisionShape& obstacle, const MeshResolver& mesh_resolver);

  int size() const noexcept { return static_cast<int>(pairs_.size()); }
  /// "LINKA.i-LINKB.j" (i, j: the shape's index among its link's shapes), "LINKA.i-obstacle".
  std::string row_name(int i) const;
  /// Fills value, rate, jacobian and drift of rows[0 .. size()) (not the bound). No allocation
  /// for sphere and capsule pairs (FCL may allocate inside for the others).
  void evaluate(const core::RobotModel& model, std::span<RowEvaluation> rows);
  const ShapeDistance& last_distance(int i) const;
  /// How the drift of row i was computed at the last evaluate().
  enum class Method {
    kExact,        ///< core points and sliding terms (see the file comment)
    kFixedPoints,  ///< overlapping cores or an unknown feature: witness points fixed on links
  };
  Method last_method(int i) const;

 private:
  /// Planes n' x <= offset of a polytope core (box, convex hull), shape frame.
  struct Face {
    Eigen::Vector3d normal;
    double offset;
  };
  struct Geometry {
    CollisionGeometry geometry;
    std::vector<Face> faces;  ///< boxes and meshes
    double tolerance = 0;     ///< distance of the witness to a feature counted as on it [m]
    int index_on_link = 0;
    std::string link;  ///< empty: the obstacle
  };
  /// A frame the shapes hang on, with its state at the current evaluate().
  struct FrameState {
    int frame = -1;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    core::Vector6d velocity = core::Vector6d::Zero();
    core::Vector6d drift = core::Vector6d::Zero();
    core::Matrix6Xd jacobian;
  };
  struct Pair {
    int geometry_a = 0, geometry_b = 0;
    int slot_a = -1, slot_b = -1;  ///< indices in frames_; -1: the world (obstacle)
    ShapeDistance last;
    Method method = Method::kExact;
  };
  /// The core point of one side and the feature it slides on (world frame).
  struct Side {
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    double radius = 0;
    int parameters = 0;
    Eigen::Vector3d tangent[2];
    Eigen::Vector3d curvature[2];  ///< d^2 x / dz^2 (the rim of a cylinder); 0 else
  };

  void add_link_shapes(const core::RobotModel& model, std::string_view link,
                       const MeshResolver& mesh_resolver, std::vector<int>& out);
  int add_geometry(const core::CollisionShape& shape, const MeshResolver& mesh_resolver,
                   std::string link, int index_on_link);
  int frame_slot(const core::RobotModel& model, int frame);
  /// The core point and feature of geometry g whose witness point is `witness`, with unit
  /// normal `outward` pointing out of the shape. False when the witness is on no feature.
  bool side(const Geometry& g, const Eigen::Isometry3d& frame_pose, const Eigen::Vector3d& witness,
            const Eigen::Vector3d& outward, Side& out) const;

  std::vector<Geometry> geometries_;
  std::vector<FrameState> frames_;
  std::vector<Pair> pairs_;
};

}  // namespace odilab::controller::detail
