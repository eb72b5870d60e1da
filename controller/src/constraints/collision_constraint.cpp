#include "odilab/controller/constraints/collision_constraint.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "constraint_support.hpp"
#include "distance_pairs.hpp"
#include "odilab/core/error.hpp"
#include "point_kinematics.hpp"

namespace odilab::controller {

namespace detail {

namespace {

/// Below this core distance [m] the normal of the cores is not used (kFixedPoints).
constexpr double kMinCoreDistance = 1e-9;

std::string link_list(const core::RobotModel& model) {
  std::string out = "a link with collision shapes (";
  std::vector<std::string> seen;
  for (const core::CollisionShape& shape : model.collision_shapes()) {
    if (std::find(seen.begin(), seen.end(), shape.link) == seen.end()) {
      out += (seen.empty() ? "" : ", ") + shape.link;
      seen.push_back(shape.link);
    }
  }
  return out + ")";
}

}  // namespace

DistancePairs::DistancePairs(const core::RobotModel& model, std::string_view link_a,
                             std::string_view link_b, const MeshResolver& mesh_resolver) {
  if (link_a == link_b) {
    throw core::InvalidInput("links", std::string(link_a) + " and " + std::string(link_b),
                             "two different links");
  }
  std::vector<int> a, b;
  add_link_shapes(model, link_a, mesh_resolver, a);
  add_link_shapes(model, link_b, mesh_resolver, b);
  for (int ga : a) {
    for (int gb : b) {
      Pair pair;
      pair.geometry_a = ga;
      pair.geometry_b = gb;
      pair.slot_a = frame_slot(model, geometries_[std::size_t(ga)].geometry.shape().frame);
      pair.slot_b = frame_slot(model, geometries_[std::size_t(gb)].geometry.shape().frame);
      pairs_.push_back(pair);
    }
  }
}

DistancePairs::DistancePairs(const core::RobotModel& model, std::string_view link_a,
                             const core::CollisionShape& obstacle,
                             const MeshResolver& mesh_resolver) {
  std::vector<int> a;
  add_link_shapes(model, link_a, mesh_resolver, a);
  core::CollisionShape world_shape = obstacle;
  world_shape.frame = -1;
  const int gb = add_geometry(world_shape, mesh_resolver, "", 0);
  for (int ga : a) {
    Pair pair;
    pair.geometry_a = ga;
    pair.geometry_b = gb;
    pair.slot_a = frame_slot(model, geometries_[std::size_t(ga)].geometry.shape().frame);
    pair.slot_b = -1;
    pairs_.push_back(pair);
  }
}

void DistancePairs::add_link_shapes(const core::RobotModel& model, std::string_view link,
                                    const MeshResolver& mesh_resolver, std::vector<int>& out) {
  const std::vector<std::string>& names = model.frame_names();
  if (std::find(names.begin(), names.end(), link) == names.end()) {
    throw core::InvalidInput("link", std::string(link) + " (unknown)", link_list(model));
  }
  int index_on_link = 0;
  for (const core::CollisionShape& shape : model.collision_shapes()) {
    if (shape.link == link) {
      out.push_back(add_geometry(shape, mesh_resolver, std::string(link), index_on_link++));
    }
  }
  if (out.empty()) {
    throw core::InvalidInput("link", std::string(link) + " (no collision shapes)",
                             link_list(model));
  }
}

int DistancePairs::add_geometry(const core::CollisionShape& shape,
                                const MeshResolver& mesh_resolver, std::string link,
                                int index_on_link) {
  Geometry g{CollisionGeometry(shape, mesh_resolver), {}, 0, index_on_link, std::move(link)};
  double extent = 0;
  switch (shape.type) {
    case core::ShapeType::kBox:
      for (int k = 0; k < 3; ++k) {
        g.faces.push_back({Eigen::Vector3d::Unit(k), 0.5 * shape.size(k)});
        g.faces.push_back({-Eigen::Vector3d::Unit(k), 0.5 * shape.size(k)});
      }
      extent = shape.size.maxCoeff();
      break;
    case core::ShapeType::kMesh: {
      const ConvexHull& hull = g.geometry.convex_hull();
      for (const std::array<int, 3>& t : hull.triangles) {
        const Eigen::Vector3d& p0 = hull.vertices[std::size_t(t[0])];
        const Eigen::Vector3d normal =
            (hull.vertices[std::size_t(t[1])] - p0).cross(hull.vertices[std::size_t(t[2])] - p0);
        if (normal.norm() > 0) {
          g.faces.push_back({normal.normalized(), normal.normalized().dot(p0)});
        }
      }
      for (const Eigen::Vector3d& p : hull.vertices) {
        extent = std::max(extent, p.norm());
      }
      break;
    }
    default:
      extent = std::max(shape.radius, shape.length);
      break;
  }
  // A witness counts as on a feature within this distance. On polytopes (boxes, hulls) GJK's
  // witness is a convex combination of vertices, exact to rounding; a looser tolerance would
  // take the nearly coplanar triangles of a hull for an extra face (and an edge for a vertex).
  // On a cylinder's curved side GJK converges more slowly.
  const bool polytope = shape.type == core::ShapeType::kBox || shape.type == core::ShapeType::kMesh;
  g.tolerance = polytope ? 1e-10 + 1e-8 * extent : 1e-7 + 1e-6 * extent;
  geometries_.push_back(std::move(g));
  return static_cast<int>(geometries_.size()) - 1;
}

int DistancePairs::frame_slot(const core::RobotModel& model, int frame) {
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    if (frames_[i].frame == frame) {
      return static_cast<int>(i);
    }
  }
  FrameState state;
  state.frame = frame;
  state.jacobian = core::Matrix6Xd::Zero(6, model.nv());
  frames_.push_back(std::move(state));
  return static_cast<int>(frames_.size()) - 1;
}

std::string DistancePairs::row_name(int i) const {
  const Pair& pair = pairs_[row_index(i, pairs_.size())];
  const Geometry& a = geometries_[std::size_t(pair.geometry_a)];
  const Geometry& b = geometries_[std::size_t(pair.geometry_b)];
  std::string name = row_name_part(a.link) + "." + std::to_string(a.index_on_link) + "-";
  if (b.link.empty()) {
    return name + "obstacle";
  }
  return name + row_name_part(b.link) + "." + std::to_string(b.index_on_link);
}

const ShapeDistance& DistancePairs::last_distance(int i) const {
  return pairs_.at(static_cast<std::size_t>(i)).last;
}

DistancePairs::Method DistancePairs::last_method(int i) const {
  return pairs_.at(static_cast<std::size_t>(i)).method;
}

bool DistancePairs::side(const Geometry& g, const Eigen::Isometry3d& frame_pose,
                         const Eigen::Vector3d& witness, const Eigen::Vector3d& outward,
                         Side& out) const {
  const core::CollisionShape& shape = g.geometry.shape();
  const Eigen::Isometry3d S = frame_pose * shape.placement;  // shape frame in the world
  const Eigen::Matrix3d& R = S.linear();
  const double tol = g.tolerance;
  out.parameters = 0;
  out.radius = 0;
  switch (shape.type) {
    case core::ShapeType::kSphere:
      out.x = S.translation();
      out.radius = shape.radius;
      return true;
    case core::ShapeType::kCapsule: {
      // The core point on the segment; it slides along the axis when inside the segment.
      out.radius = shape.radius;
      const double half = 0.5 * shape.length;
      const double z = (S.inverse() * (witness - shape.radius * outward)).z();
      out.x = S * Eigen::Vector3d(0, 0, std::clamp(z, -half, half));
      if (std::abs(z) < half - tol) {
        out.parameters = 1;
        out.tangent[0] = R.col(2);
        out.curvature[0].setZero();
      }
      return true;
    }
    case core::ShapeType::kCylinder: {
      const Eigen::Vector3d p = S.inverse() * witness;
      const double rho = p.head<2>().norm();
      const double half = 0.5 * shape.length;
      const bool on_side = std::abs(rho - shape.radius) <= tol && std::abs(p.z()) <= half + tol;
      const bool on_cap = std::abs(std::abs(p.z()) - half) <= tol && rho <= shape.radius + tol;
      if (on_side && !on_cap) {
        // Side: a point of the axis swept by the radius, sliding along the axis.
        out.x = S * Eigen::Vector3d(0, 0, p.z());
        out.radius = shape.radius;
        out.parameters = 1;
        out.tangent[0] = R.col(2);
        out.curvature[0].setZero();
        return true;
      }
      out.x = witness;
      if (on_cap && !on_side) {
        out.parameters = 2;
        out.tangent[0] = R.col(0);
        out.tangent[1] = R.col(1);
        out.curvature[0].setZero();
        out.curvature[1].setZero();
        return true;
      }
      if (on_cap && on_side && rho > 0) {
        // Rim: a circle of radius R, arc-length parameter: tangent e_z x radial, curvature
        // -radial / R.
        const Eigen::Vector3d radial(p.x() / rho, p.y() / rho, 0);
        out.parameters = 1;
        out.tangent[0] = R * Eigen::Vector3d(-radial.y(), radial.x(), 0);
        out.curvature[0] = -(R * radial) / shape.radius;
        return true;
      }
      return false;
    }
    case core::ShapeType::kBox:
    case core::ShapeType::kMesh: {
      const Eigen::Vector3d p = S.inverse() * witness;
      // An orthonormal basis of the normals of the faces the witness lies on.
      Eigen::Vector3d basis[3];
      int rank = 0;
      for (const Face& face : g.faces) {
        const double gap = face.normal.dot(p) - face.offset;
        if (gap > tol) {
          return false;  // the witness is outside the shape
        }
        if (gap < -tol || rank == 3) {
          continue;
        }
        Eigen::Vector3d n = face.normal;
        for (int k = 0; k < rank; ++k) {
          n -= basis[k] * basis[k].dot(n);
        }
        if (n.norm() > 1e-6) {
          basis[rank++] = n.normalized();
        }
      }
      out.x = witness;
      if (rank == 0) {
        return false;  // inside: no feature
      }
      if (rank == 1) {
        // A face: two tangents orthonormal to its normal.
        const Eigen::Vector3d& n = basis[0];
        const Eigen::Vector3d t0 =
            (std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY())
                .cross(n)
                .normalized();
        out.parameters = 2;
        out.tangent[0] = R * t0;
        out.tangent[1] = R * n.cross(t0);
      } else if (rank == 2) {
        out.parameters = 1;  // an edge
        out.tangent[0] = R * basis[0].cross(basis[1]).normalized();
      }
      out.curvature[0].setZero();
      out.curvature[1].setZero();
      return true;
    }
  }
  return false;
}

void DistancePairs::evaluate(const core::RobotModel& model, std::span<RowEvaluation> rows) {
  check_rows(rows, size(), model.nv());
  for (FrameState& f : frames_) {
    f.pose = model.frame_pose(f.frame);
    f.velocity = model.frame_velocity(f.frame);
    f.drift = model.frame_jacobian_drift(f.frame);
    model.frame_jacobian(f.frame, f.jacobian);
  }
  static const FrameState kWorld;  // the obstacle's: identity pose, at rest
  for (std::size_t i = 0; i < pairs_.size(); ++i) {
    Pair& pair = pairs_[i];
    RowEvaluation& out = rows[i];
    const Geometry& ga = geometries_[std::size_t(pair.geometry_a)];
    const Geometry& gb = geometries_[std::size_t(pair.geometry_b)];
    const FrameState& fa = pair.slot_a >= 0 ? frames_[std::size_t(pair.slot_a)] : kWorld;
    const FrameState& fb = pair.slot_b >= 0 ? frames_[std::size_t(pair.slot_b)] : kWorld;

    // eq. 8: s = d(q), the signed distance of the two shapes.
    const ShapeDistance sd = shape_distance(ga.geometry, fa.pose, gb.geometry, fb.pose);
    pair.last = sd;
    out.value = sd.distance;

    Side a, b;
    bool exact =
        side(ga, fa.pose, sd.point_a, sd.normal, a) && side(gb, fb.pose, sd.point_b, -sd.normal, b);
    // D = |x_b - x_a|, signed: negative when the cores overlap (penetration of shapes without
    // a swept radius, or a sphere's centre inside a box), where x_b - x_a = D n still holds
    // and the same formulas apply with the signed D.
    const Eigen::Vector3d delta = b.x - a.x;
    const double D = delta.dot(sd.normal) >= 0 ? delta.norm() : -delta.norm();
    exact = exact && std::abs(D) > kMinCoreDistance;
    Eigen::Vector3d n = sd.normal;
    if (exact) {
      n = delta / D;
    } else {
      // Touching cores or a witness on no feature: the witness points fixed on their links,
      // no normal-rotation or sliding term.
      a.x = sd.point_a;
      b.x = sd.point_b;
      a.parameters = b.parameters = 0;
    }
    pair.method = exact ? Method::kExact : Method::kFixedPoints;

    // The core points fixed on their links: r = x - o, velocity, acceleration drift.
    const Eigen::Vector3d ra = a.x - fa.pose.translation();
    const Eigen::Vector3d rb = b.x - fb.pose.translation();
    const Eigen::Vector3d va = point_velocity(fa.velocity, ra);
    const Eigen::Vector3d vb = point_velocity(fb.velocity, rb);
    const Eigen::Vector3d dv = vb - va;

    // ddot = n' (v_xb - v_xa), J_d = n' (J_xb - J_xa) (eq. 8).
    out.rate = n.dot(dv);
    out.jacobian.setZero();
    if (pair.slot_b >= 0) {
      add_directional_point_row(fb.jacobian, rb, n, 1.0, out.jacobian);
    }
    if (pair.slot_a >= 0) {
      add_directional_point_row(fa.jacobian, ra, n, -1.0, out.jacobian);
    }
    // Fixed-point part of the drift: n' (drift_xb - drift_xa).
    out.drift =
        n.dot(point_drift(fb.drift, fb.velocity, rb) - point_drift(fa.drift, fa.velocity, ra));
    if (!exact) {
      continue;
    }
    // Rotation of the normal: |P (v_xb - v_xa)|^2 / D.
    const Eigen::Vector3d Pdv = dv - n * n.dot(dv);
    out.drift += Pdv.squaredNorm() / D;

    // Sliding of the core points on their features: - f_zt' f_zz^-1 f_zt.
    const int k = a.parameters + b.parameters;
    if (k == 0) {
      continue;
    }
    Eigen::Vector3d T[4], K[4], omega[4];
    double sign[4];
    int m = 0;
    for (int j = 0; j < a.parameters; ++j, ++m) {
      T[m] = a.tangent[j];
      K[m] = a.curvature[j];
      omega[m] = fa.velocity.head<3>();
      sign[m] = -1;
    }
    for (int j = 0; j < b.parameters; ++j, ++m) {
      T[m] = b.tangent[j];
      K[m] = b.curvature[j];
      omega[m] = fb.velocity.head<3>();
      sign[m] = +1;
    }
    // Fixed 4 x 4 (unused parameters: identity / D, g = 0, so they add nothing).
    Eigen::Matrix4d H = Eigen::Matrix4d::Identity() / D;
    Eigen::Vector4d g = Eigen::Vector4d::Zero();
    for (int r = 0; r < k; ++r) {
      const Eigen::Vector3d PT = T[r] - n * n.dot(T[r]);
      // f_zt: d/dt of -n' x_z (side a) or n' y_z (side b) at fixed z.
      g(r) = sign[r] * (PT.dot(dv) / D + n.dot(omega[r].cross(T[r])));
      for (int c = 0; c < k; ++c) {
        H(r, c) = sign[r] * sign[c] * PT.dot(T[c]) / D;
      }
      H(r, r) += sign[r] * n.dot(K[r]);
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(H);
    const double largest = std::max(eigen.eigenvalues().cwiseAbs().maxCoeff(), 1.0 / std::abs(D));
    double sliding = 0;  // g' H^+ g (pseudo-inverse: parallel features give a singular H)
    for (int r = 0; r < 4; ++r) {
      const double lambda = eigen.eigenvalues()(r);
      if (std::abs(lambda) > 1e-12 * largest) {
        const double projection = eigen.eigenvectors().col(r).dot(g);
        sliding += projection * projection / lambda;
      }
    }
    out.drift -= sliding;
  }
}

}  // namespace detail

CollisionConstraint::CollisionConstraint(const core::RobotModel& model, std::string_view link_a,
                                         std::string_view link_b, BoundFunction delta_min,
                                         std::string name, const MeshResolver& mesh_resolver)
    : Constraint(std::move(name)),
      pairs_(std::make_unique<detail::DistancePairs>(model, link_a, link_b, mesh_resolver)),
      delta_min_(std::move(delta_min)) {
  if (!delta_min_) {
    throw core::InvalidInput("delta_min", "an empty function", "a bound function");
  }
}

CollisionConstraint::CollisionConstraint(const core::RobotModel& model, std::string_view link_a,
                                         const core::CollisionShape& obstacle,
                                         BoundFunction delta_min, std::string name,
                                         const MeshResolver& mesh_resolver)
    : Constraint(std::move(name)),
      pairs_(std::make_unique<detail::DistancePairs>(model, link_a, obstacle, mesh_resolver)),
      delta_min_(std::move(delta_min)) {
  if (!delta_min_) {
    throw core::InvalidInput("delta_min", "an empty function", "a bound function");
  }
}

CollisionConstraint::~CollisionConstraint() = default;

int CollisionConstraint::size() const noexcept {
  return pairs_->size();
}

std::string CollisionConstraint::row_name(int i) const {
  return pairs_->row_name(i);
}

void CollisionConstraint::evaluate(const core::RobotModel& model, double t_s,
                                   std::span<RowEvaluation> rows) {
  pairs_->evaluate(model, rows);
  // eq. 8: d(q) - delta_min(t) >= 0; one bound for every pair.
  const BoundSignal bound = delta_min_(t_s);
  for (int i = 0; i < size(); ++i) {
    rows[std::size_t(i)].bound = bound;
  }
}

const ShapeDistance& CollisionConstraint::last_distance(int i) const {
  return pairs_->last_distance(i);
}

}  // namespace odilab::controller
