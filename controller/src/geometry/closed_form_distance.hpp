#pragma once

/// @file
/// Exact signed distances between sphere-swept points and segments (spheres and capsules),
/// world frame, without allocation. Internal to the controller library.

#include <Eigen/Core>

#include "odilab/controller/geometry/shape_distance.hpp"

namespace odilab::controller::detail {

/// Parameters s, t in [0, 1] of a closest pair of points p0 + s (p1 - p0), q0 + t (q1 - q0) of
/// two segments (either may be a point). For parallel segments that overlap (seen along
/// their direction), the pair in the middle of the overlap.
struct SegmentParameters {
  double s = 0, t = 0;
};
SegmentParameters closest_segment_parameters(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                             const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);

/// Parameter t in [0, 1] of the point of segment q0 q1 closest to p.
double closest_point_parameter(const Eigen::Vector3d& p, const Eigen::Vector3d& q0,
                               const Eigen::Vector3d& q1);

/// Signed distance of the sets {x : |x - core_a| <= radius_a} and the same for b, given their
/// closest core points qa and qb; `fallback` is the normal used when |qb - qa| is below
/// 1e-12 m (a unit vector chosen by the caller).
ShapeDistance swept_distance(const Eigen::Vector3d& qa, double radius_a, const Eigen::Vector3d& qb,
                             double radius_b, const Eigen::Vector3d& fallback);

/// Sphere (centre ca, radius ra) and sphere (cb, rb); fallback normal +z.
ShapeDistance sphere_sphere(const Eigen::Vector3d& ca, double ra, const Eigen::Vector3d& cb,
                            double rb);

/// Sphere a (centre c, radius ra) and capsule b (segment q0 q1, radius rb).
ShapeDistance sphere_capsule(const Eigen::Vector3d& c, double ra, const Eigen::Vector3d& q0,
                             const Eigen::Vector3d& q1, double rb);

/// Capsule a (segment p0 p1, radius ra) and capsule b (segment q0 q1, radius rb).
ShapeDistance capsule_capsule(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double ra,
                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, double rb);

/// The unit vector perpendicular to `axis` (unit or zero) closest to +z; +x when axis is along z.
Eigen::Vector3d perpendicular_towards_z(const Eigen::Vector3d& axis);

/// The same result seen from the other side: a and b swapped.
inline ShapeDistance swapped(const ShapeDistance& d) {
  ShapeDistance r;
  r.distance = d.distance;
  r.point_a = d.point_b;
  r.point_b = d.point_a;
  r.normal = -d.normal;
  return r;
}

}  // namespace odilab::controller::detail
