#include "friction_cone.hpp"

#include <cmath>
#include <numbers>

namespace odilab::controller::detail {

void friction_cone_edges(const Eigen::Vector3d& normal, double mu,
                         Eigen::Ref<Eigen::Matrix3Xd> edges) {
  const Eigen::Vector3d n = normal.normalized();
  // t1: the world axis least aligned with n, made orthogonal to it.
  Eigen::Index least = 0;
  n.cwiseAbs().minCoeff(&least);
  Eigen::Vector3d t1 = Eigen::Vector3d::Unit(least);
  t1 = (t1 - t1.dot(n) * n).normalized();
  const Eigen::Vector3d t2 = n.cross(t1);
  const Eigen::Index count = edges.cols();
  const double scale = 1.0 / std::sqrt(1.0 + mu * mu);
  for (Eigen::Index k = 0; k < count; ++k) {
    const double a = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(count);
    edges.col(k) = scale * (n + mu * (std::cos(a) * t1 + std::sin(a) * t2));  // eq. 2
  }
}

}  // namespace odilab::controller::detail
