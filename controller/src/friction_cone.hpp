#pragma once

// The linearised friction cone of a contact point (eq. 2): the force is f = G beta, beta >= 0,
// with the columns of G the unit edges of the pyramid inscribed in the Coulomb cone
// |f_t| <= mu f_n around the unit normal n.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace odilab::controller::detail {

/// Fills the 3 x count matrix `edges`: column k = (n + mu (cos a_k t1 + sin a_k t2)) /
/// sqrt(1 + mu^2), a_k = 2 pi k / count, with t1, t2 a right-handed tangent basis of the unit
/// `normal`.
void friction_cone_edges(const Eigen::Vector3d& normal, double mu,
                         Eigen::Ref<Eigen::Matrix3Xd> edges);

}  // namespace odilab::controller::detail
