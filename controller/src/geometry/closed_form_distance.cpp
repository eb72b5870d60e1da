#include "closed_form_distance.hpp"

#include <algorithm>
#include <cmath>

namespace odilab::controller::detail {
namespace {

/// Below this squared length [m^2] a segment is treated as a point.
constexpr double kPointSegment = 1e-24;
/// Below this distance [m] between core points the normal is the caller's fallback.
constexpr double kCoincident = 1e-12;
/// Segments with sin^2 of their angle below this are parallel (the closest pair is then
/// taken in the middle of their overlap; the distance differs from the exact one by at most
/// 1e-8 times the segment length).
constexpr double kParallelSin2 = 1e-16;

double clamp01(double x) {
  return std::clamp(x, 0.0, 1.0);
}

}  // namespace

double closest_point_parameter(const Eigen::Vector3d& p, const Eigen::Vector3d& q0,
                               const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d = q1 - q0;
  const double e = d.squaredNorm();
  if (e <= kPointSegment) {
    return 0.0;
  }
  return clamp01((p - q0).dot(d) / e);
}

SegmentParameters closest_segment_parameters(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                             const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  // Minimise |p0 + s d1 - q0 - t d2|^2 over the unit square (the classical derivation, e.g.
  // Ericson, Real-Time Collision Detection, sec. 5.1.9), with the parallel case taken apart.
  const Eigen::Vector3d d1 = p1 - p0;
  const Eigen::Vector3d d2 = q1 - q0;
  const Eigen::Vector3d r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  if (a <= kPointSegment && e <= kPointSegment) {
    return {0.0, 0.0};
  }
  if (a <= kPointSegment) {
    return {0.0, clamp01(f / e)};
  }
  const double c = d1.dot(r);
  if (e <= kPointSegment) {
    return {clamp01(-c / a), 0.0};
  }
  const double b = d1.dot(d2);
  const double denominator = a * e - b * b;  // a e sin^2(angle) >= 0
  double s = 0.0;
  if (denominator > kParallelSin2 * a * e) {
    s = clamp01((b * f - c * e) / denominator);
  } else {
    // Parallel: every point of the overlap (along d1) is at the same distance; take the
    // middle of it. Parameters on P of q0 and q1:
    const double s_q0 = -c / a;
    const double s_q1 = (b - c) / a;
    const double lo = std::max(0.0, std::min(s_q0, s_q1));
    const double hi = std::min(1.0, std::max(s_q0, s_q1));
    if (lo <= hi) {
      s = 0.5 * (lo + hi);
      return {s, clamp01((b * s + f) / e)};
    }
    s = 0.0;  // no overlap: the closest pair involves end points, found below
  }
  double t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = clamp01(-c / a);
  } else if (t > 1.0) {
    t = 1.0;
    s = clamp01((b - c) / a);
  }
  return {s, t};
}

Eigen::Vector3d perpendicular_towards_z(const Eigen::Vector3d& axis) {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ() - axis.z() * axis;
  if (n.squaredNorm() < 1e-18) {
    n = Eigen::Vector3d::UnitX() - axis.x() * axis;
  }
  return n.normalized();
}

ShapeDistance swept_distance(const Eigen::Vector3d& qa, double radius_a, const Eigen::Vector3d& qb,
                             double radius_b, const Eigen::Vector3d& fallback) {
  const Eigen::Vector3d delta = qb - qa;
  const double core = delta.norm();
  ShapeDistance out;
  if (core > kCoincident) {
    out.normal = delta / core;
  } else {
    out.normal = fallback;
  }
  out.distance = core - radius_a - radius_b;
  out.point_a = qa + radius_a * out.normal;
  out.point_b = qb - radius_b * out.normal;
  return out;
}

ShapeDistance sphere_sphere(const Eigen::Vector3d& ca, double ra, const Eigen::Vector3d& cb,
                            double rb) {
  return swept_distance(ca, ra, cb, rb, Eigen::Vector3d::UnitZ());
}

ShapeDistance sphere_capsule(const Eigen::Vector3d& c, double ra, const Eigen::Vector3d& q0,
                             const Eigen::Vector3d& q1, double rb) {
  const double t = closest_point_parameter(c, q0, q1);
  const Eigen::Vector3d q = q0 + t * (q1 - q0);
  Eigen::Vector3d axis = q1 - q0;
  const double length = axis.norm();
  axis = length > 0.0 ? Eigen::Vector3d(axis / length) : Eigen::Vector3d::Zero();
  return swept_distance(c, ra, q, rb, perpendicular_towards_z(axis));
}

ShapeDistance capsule_capsule(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double ra,
                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, double rb) {
  const SegmentParameters st = closest_segment_parameters(p0, p1, q0, q1);
  const Eigen::Vector3d qa = p0 + st.s * (p1 - p0);
  const Eigen::Vector3d qb = q0 + st.t * (q1 - q0);
  // The fallback for intersecting segments: their common perpendicular (towards +z), or for
  // parallel (or point-like) ones a perpendicular of either axis.
  Eigen::Vector3d ua = p1 - p0;
  Eigen::Vector3d ub = q1 - q0;
  ua =
      ua.squaredNorm() > kPointSegment ? Eigen::Vector3d(ua.normalized()) : Eigen::Vector3d::Zero();
  ub =
      ub.squaredNorm() > kPointSegment ? Eigen::Vector3d(ub.normalized()) : Eigen::Vector3d::Zero();
  Eigen::Vector3d fallback = ua.cross(ub);
  if (fallback.squaredNorm() > 1e-18) {
    fallback.normalize();
    if (fallback.z() < 0.0) {
      fallback = -fallback;
    }
  } else {
    fallback = perpendicular_towards_z(ua.squaredNorm() > 0.0 ? ua : ub);
  }
  return swept_distance(qa, ra, qb, rb, fallback);
}

}  // namespace odilab::controller::detail
