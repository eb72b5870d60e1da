#pragma once

// The contacts of a floating-base TaskSpaceController: for each contact frame its 6 rows
// Xdd + gamma Xd = 0, and for each of its points the linearised friction cone (eq. 2) mapped
// to generalized forces J_p' G_p.

#include "odilab/controller/task_space_controller.hpp"
#include "odilab/core/robot_model.hpp"

#include <Eigen/Core>
#include <vector>

namespace odilab::controller::detail {

class ContactSet {
 public:
  /// Validates and adds a contact; throws core::InvalidInput naming "contact" (fixed base),
  /// "frame", "points", "normal", "friction", "generators" or "gamma".
  void add(const core::RobotModel& model, const Contact& contact);
  /// Sizes the buffers for a model with nv velocities (after every add()).
  void resize(int nv);

  /// At the model's current state: the stacked frame Jacobians J_c (6 n_c x nv), the contact
  /// rows' right-hand side -(Jdot_c v + gamma J_c v), and the generalized force of every cone
  /// coefficient, column k of force_map() = J_p' g_k (nv x generators()).
  void evaluate(const core::RobotModel& model);

  /// The force at every point, f_p = G_p beta_p (3 per point, world frame) into `forces`
  /// (sized 3 points()).
  void point_forces(const Eigen::VectorXd& beta, Eigen::VectorXd& forces) const;

  int frames() const noexcept { return static_cast<int>(entries_.size()); }
  /// Number of contact points (all frames).
  int points() const noexcept { return points_; }
  /// Number of cone coefficients beta (sum over points of the edges).
  int generators() const noexcept { return generators_; }
  const Eigen::MatrixXd& jacobians() const noexcept { return jacobians_; }
  const Eigen::VectorXd& rhs() const noexcept { return rhs_; }
  const Eigen::MatrixXd& force_map() const noexcept { return force_map_; }

 private:
  struct Entry {
    int frame;
    std::vector<Eigen::Vector3d> points;  ///< in the frame
    Eigen::Matrix3Xd edges;               ///< unit cone edges, world frame (eq. 2)
    double gamma;
  };
  std::vector<Entry> entries_;
  int generators_ = 0;
  int points_ = 0;
  Eigen::MatrixXd jacobians_, force_map_;
  Eigen::VectorXd rhs_;
  core::Matrix6Xd frame_jacobian_;
  Eigen::Matrix3Xd point_jacobian_;
};

}  // namespace odilab::controller::detail
