#pragma once

/// @file
/// A core::RobotModel that replays the quantities another model computed at a few recorded
/// states: its queries copy stored values and never allocate, so a controller tick on it
/// shows the controller's own allocations (Simbody allocates inside some queries).

#include <Eigen/Core>
#include <stdexcept>
#include <vector>

#include "odilab/core/robot_model.hpp"

namespace odilab::controller::test {

class ReplayModel final : public core::RobotModel {
 public:
  /// Replays `source` (which must outlive this model for the names, joints and shapes).
  explicit ReplayModel(core::RobotModel& source) : source_(&source) {}

  /// Records every query of `source` at (q, v).
  void record(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    source_->set_state(q, v);
    Entry e;
    e.q = source_->q();
    e.v = source_->v();
    e.M.resize(nv(), nv());
    source_->mass_matrix(e.M);
    e.N.resize(nv());
    source_->bias_forces(e.N);
    const auto frames = source_->frame_names().size();
    for (std::size_t f = 0; f < frames; ++f) {
      const int i = static_cast<int>(f);
      e.pose.push_back(source_->frame_pose(i));
      e.velocity.push_back(source_->frame_velocity(i));
      e.drift.push_back(source_->frame_jacobian_drift(i));
      core::Matrix6Xd J(6, nv());
      source_->frame_jacobian(i, J);
      e.jacobian.push_back(J);
    }
    e.com = source_->com();
    e.com_jacobian.resize(3, nv());
    source_->com_jacobian(e.com_jacobian);
    e.com_drift = source_->com_jacobian_drift();
    entries_.push_back(std::move(e));
  }

  int nq() const noexcept override { return source_->nq(); }
  int nv() const noexcept override { return source_->nv(); }
  bool floating_base() const noexcept override { return source_->floating_base(); }
  const std::vector<core::JointInfo>& joints() const noexcept override { return source_->joints(); }
  double total_mass() const noexcept override { return source_->total_mass(); }
  const std::vector<std::string>& frame_names() const noexcept override {
    return source_->frame_names();
  }
  int frame_index(std::string_view name) const override { return source_->frame_index(name); }
  Eigen::VectorXd neutral_configuration() const override {
    return source_->neutral_configuration();
  }

  /// Selects the recorded state equal (bit for bit) to (q, v); throws std::logic_error when
  /// there is none.
  void set_state(const Eigen::Ref<const Eigen::VectorXd>& q,
                 const Eigen::Ref<const Eigen::VectorXd>& v) override {
    for (std::size_t k = 0; k < entries_.size(); ++k) {
      if (entries_[k].q == q && entries_[k].v == v) {
        current_ = k;
        return;
      }
    }
    throw std::logic_error("ReplayModel: state not recorded");
  }
  const Eigen::VectorXd& q() const noexcept override { return entry().q; }
  const Eigen::VectorXd& v() const noexcept override { return entry().v; }

  void mass_matrix(Eigen::Ref<Eigen::MatrixXd> M) const override { M = entry().M; }
  void bias_forces(Eigen::Ref<Eigen::VectorXd> N) const override { N = entry().N; }
  Eigen::Isometry3d frame_pose(int frame) const override { return entry().pose[at(frame)]; }
  core::Vector6d frame_velocity(int frame) const override { return entry().velocity[at(frame)]; }
  void frame_jacobian(int frame, Eigen::Ref<core::Matrix6Xd> J) const override {
    J = entry().jacobian[at(frame)];
  }
  core::Vector6d frame_jacobian_drift(int frame) const override { return entry().drift[at(frame)]; }
  Eigen::Vector3d com() const override { return entry().com; }
  void com_jacobian(Eigen::Ref<core::Matrix3Xd> Jc) const override { Jc = entry().com_jacobian; }
  Eigen::Vector3d com_jacobian_drift() const override { return entry().com_drift; }
  const std::vector<core::CollisionShape>& collision_shapes() const noexcept override {
    return source_->collision_shapes();
  }

 private:
  struct Entry {
    Eigen::VectorXd q, v, N;
    Eigen::MatrixXd M;
    std::vector<Eigen::Isometry3d> pose;
    std::vector<core::Vector6d> velocity, drift;
    std::vector<core::Matrix6Xd> jacobian;
    Eigen::Vector3d com, com_drift;
    core::Matrix3Xd com_jacobian;
  };
  const Entry& entry() const noexcept { return entries_[current_]; }
  static std::size_t at(int frame) { return static_cast<std::size_t>(frame); }

  core::RobotModel* source_;
  std::vector<Entry> entries_;
  std::size_t current_ = 0;
};

}  // namespace odilab::controller::test
