// Tasks against finite differences of the model quantity along q(t) = q0 + v t + a t^2/2 on
// odilab_arm7: d/dt x = J v and d^2/dt^2 x = J a + drift; the orientation error against a
// closed form; gains and validation.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <iostream>
#include <numbers>
#include <random>

#include "controller_support.hpp"
#include "odilab/controller/tasks/com_task.hpp"
#include "odilab/controller/tasks/frame_orientation_task.hpp"
#include "odilab/controller/tasks/frame_position_task.hpp"
#include "odilab/controller/tasks/posture_task.hpp"

namespace odilab::controller {
namespace {

using test::parameter_of;

/// The trajectory q(t) = q0 + v0 t + a t^2 / 2 (fixed base: qdot = v).
struct Trajectory {
  Eigen::VectorXd q0, v0, a;
  Eigen::VectorXd q(double t) const { return q0 + t * v0 + 0.5 * t * t * a; }
  Eigen::VectorXd v(double t) const { return v0 + t * a; }
};

class TaskDerivatives : public ::testing::Test {
 protected:
  TaskDerivatives() : model(test::arm7_tree()) {}

  Trajectory random_trajectory() {
    return {test::random_configuration(model, rng, 0.8), test::random_velocity(model, rng, 1.0),
            test::random_velocity(model, rng, 2.0)};
  }

  TaskEvaluation evaluate(const Task& task, const Trajectory& path, double t) {
    model.set_state(path.q(t), path.v(t));
    TaskEvaluation e;
    e.resize(task.dimension(), model.nv());
    task.evaluate(model, e);
    return e;
  }

  /// Checks J v against the first and J a + drift against the second central difference of
  /// x(t) (the model quantity, read at the trajectory's state) for 10 random trajectories.
  void expect_derivatives(const Task& task,
                          const std::function<Eigen::VectorXd(const Trajectory&, double)>& x) {
    for (int trial = 0; trial < 10; ++trial) {
      const Trajectory path = random_trajectory();
      const double h1 = 1e-5, h2 = 2e-4;
      const Eigen::VectorXd xd = (x(path, h1) - x(path, -h1)) / (2 * h1);
      const Eigen::VectorXd xdd = (x(path, h2) - 2 * x(path, 0) + x(path, -h2)) / (h2 * h2);
      const TaskEvaluation e = evaluate(task, path, 0.0);
      const Eigen::VectorXd jv = e.jacobian * path.v0;
      const Eigen::VectorXd acceleration = e.jacobian * path.a + e.drift;
      EXPECT_LT((jv - xd).lpNorm<Eigen::Infinity>(), 1e-7) << task.name() << " trial " << trial;
      EXPECT_LT((e.velocity - xd).lpNorm<Eigen::Infinity>(), 1e-7) << task.name();
      EXPECT_LT((acceleration - xdd).lpNorm<Eigen::Infinity>(), 1e-5 * (1 + xdd.norm()))
          << task.name() << " trial " << trial;
      max_velocity_error = std::max(max_velocity_error, (jv - xd).lpNorm<Eigen::Infinity>());
      max_acceleration_error =
          std::max(max_acceleration_error, (acceleration - xdd).lpNorm<Eigen::Infinity>());
    }
    std::cout << task.name() << ": max |J v - xd| " << max_velocity_error
              << ", max |J a + drift - xdd| " << max_acceleration_error << "\n";
    RecordProperty("max_velocity_error", test::scientific(max_velocity_error));
    RecordProperty("max_acceleration_error", test::scientific(max_acceleration_error));
  }

  plants::SimbodyRobotModel model;
  std::mt19937 rng{20261214};
  double max_velocity_error = 0, max_acceleration_error = 0;
};

TEST_F(TaskDerivatives, PostureTask) {
  const Eigen::VectorXd target = Eigen::VectorXd::LinSpaced(7, -0.3, 0.3);
  const PostureTask task(model, target, TaskGains{});
  expect_derivatives(task, [&](const Trajectory& p, double t) { return p.q(t); });
  const Trajectory path = random_trajectory();
  const TaskEvaluation e = evaluate(task, path, 0.0);
  EXPECT_LT((e.error - (target - path.q0)).norm(), 1e-15);
  EXPECT_TRUE(e.jacobian.isIdentity());
}

// A continuous joint turns the short way: from q = 3 rad to the target -3 rad the error is
// 2 pi - 6 = +0.283 rad, not -6 rad; a revolute joint's error is not wrapped.
TEST(PostureTask, ContinuousJointErrorIsWrappedIntoMinusPiPi) {
  const plants::KinematicTree tree = plants::make_kinematic_tree(plants::parse_urdf(R"(
<robot name="wheel_arm">
  <link name="base"/>
  <joint name="wheel" type="continuous">
    <parent link="base"/><child link="disc"/><axis xyz="0 0 1"/>
  </joint>
  <link name="disc">
    <inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="disc"/><child link="bar"/><origin xyz="0.1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-4" upper="4" effort="10" velocity="1"/>
  </joint>
  <link name="bar">
    <inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
</robot>)"),
                                                                 false);
  plants::SimbodyRobotModel model(tree);
  ASSERT_EQ(model.joints()[0].type, core::JointType::kContinuous);
  const PostureTask task(model, Eigen::Vector2d(-3.0, -3.0), TaskGains{});
  model.set_state(Eigen::Vector2d(3.0, 3.0), Eigen::Vector2d::Zero());
  TaskEvaluation e;
  e.resize(task.dimension(), model.nv());
  task.evaluate(model, e);
  EXPECT_NEAR(e.error(0), 2 * std::numbers::pi - 6.0, 1e-15);
  EXPECT_EQ(e.error(1), -6.0);
  // Within half a turn nothing changes.
  model.set_state(Eigen::Vector2d(-2.0, -2.0), Eigen::Vector2d::Zero());
  task.evaluate(model, e);
  EXPECT_NEAR(e.error(0), -1.0, 1e-15);
}

TEST_F(TaskDerivatives, FramePositionTaskWithAnOffset) {
  const Eigen::Vector3d offset(0.05, -0.02, 0.1), target(0.3, 0.2, 0.6);
  const FramePositionTask task(model, "tool0", target, TaskGains{}, offset);
  const int frame = model.frame_index("tool0");
  auto point = [&](const Trajectory& p, double t) -> Eigen::VectorXd {
    model.set_state(p.q(t), p.v(t));
    return model.frame_pose(frame) * offset;
  };
  expect_derivatives(task, point);
  const Trajectory path = random_trajectory();
  const Eigen::VectorXd p0 = point(path, 0.0);
  EXPECT_LT((evaluate(task, path, 0.0).error - (target - p0)).norm(), 1e-14);
  EXPECT_EQ(task.name(), "position_tool0");
}

TEST_F(TaskDerivatives, ComTask) {
  const ComTask task(model, Eigen::Vector3d(0.1, 0, 0.5), TaskGains{});
  expect_derivatives(task, [&](const Trajectory& p, double t) -> Eigen::VectorXd {
    model.set_state(p.q(t), p.v(t));
    return model.com();
  });
}

/// The rotation vector of R (angle in [0, pi)), computed from the trace and the skew part.
Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R) {
  const double angle = std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0));
  const Eigen::Vector3d w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return angle < 1e-12 ? Eigen::Vector3d(0.5 * w)
                       : Eigen::Vector3d(angle / (2 * std::sin(angle)) * w);
}

TEST_F(TaskDerivatives, FrameOrientationTaskVelocityIsOmega) {
  const FrameOrientationTask task(model, "link5", Eigen::Matrix3d::Identity(), TaskGains{});
  const int frame = model.frame_index("link5");
  auto R = [&](const Trajectory& p, double t) -> Eigen::Matrix3d {
    model.set_state(p.q(t), p.v(t));
    return model.frame_pose(frame).linear();
  };
  // omega(t) = vee(log(R(t + h) R(t - h)')) / (2h), then omegadot by a central difference of it.
  auto omega = [&](const Trajectory& p, double t) -> Eigen::VectorXd {
    const double h = 1e-5;
    return rotation_vector(R(p, t + h) * R(p, t - h).transpose()) / (2 * h);
  };
  for (int trial = 0; trial < 10; ++trial) {
    const Trajectory path = random_trajectory();
    const double H = 1e-3;
    const Eigen::Vector3d w = omega(path, 0.0);
    const Eigen::Vector3d wd = (omega(path, H) - omega(path, -H)) / (2 * H);
    const TaskEvaluation e = evaluate(task, path, 0.0);
    EXPECT_LT((e.jacobian * path.v0 - w).lpNorm<Eigen::Infinity>(), 1e-7);
    EXPECT_LT((e.velocity - w).lpNorm<Eigen::Infinity>(), 1e-7);
    EXPECT_LT((e.jacobian * path.a + e.drift - wd).lpNorm<Eigen::Infinity>(),
              1e-5 * (1 + wd.norm()));
  }
}

TEST_F(TaskDerivatives, OrientationErrorIsTheRotationFromTheFrameToTheTarget) {
  const int frame = model.frame_index("tool0");
  for (int trial = 0; trial < 10; ++trial) {
    const Trajectory path = random_trajectory();
    model.set_state(path.q0, path.v0);
    const Eigen::Matrix3d R = model.frame_pose(frame).linear();
    // R* = Rot(axis, angle) R: the world-frame rotation taking R to R* is about one axis.
    const Eigen::Vector3d axis = Eigen::Vector3d(1.0 + trial, 2.0, -3.0).normalized();
    const double angle = 0.3 * (trial + 1);  // up to 3.0 rad
    const Eigen::Matrix3d target = Eigen::AngleAxisd(angle, axis).toRotationMatrix() * R;
    const FrameOrientationTask task(model, "tool0", target, TaskGains{});
    const TaskEvaluation e = evaluate(task, path, 0.0);
    EXPECT_LT((e.error - angle * axis).norm(), 1e-12) << "angle " << angle;
  }
  // A joint rotation: tool0 turned by joint7 (about its z axis) by delta has e = delta z7.
  Trajectory path = random_trajectory();
  Eigen::VectorXd q_target = path.q0;
  const double delta = 0.4;
  q_target(6) += delta;
  model.set_state(q_target, path.v0);
  const Eigen::Matrix3d target = model.frame_pose(frame).linear();
  model.set_state(path.q0, path.v0);
  const Eigen::Vector3d z7 = model.frame_pose(model.frame_index("link7")).linear().col(2);
  const FrameOrientationTask task(model, "tool0", target, TaskGains{});
  EXPECT_LT((evaluate(task, path, 0.0).error - delta * z7).norm(), 1e-12);
}

TEST(TaskGains, CriticalDampingIsResolved) {
  plants::SimbodyRobotModel model(test::arm7_tree());
  PostureTask task(model, Eigen::VectorXd::Zero(7), TaskGains{2.0, 25.0, -1.0});
  EXPECT_EQ(task.weight(), 2.0);
  EXPECT_EQ(task.stiffness(), 25.0);
  EXPECT_DOUBLE_EQ(task.damping(), 10.0);  // 2 sqrt(Kp)
  task.set_gains(TaskGains{1.0, 16.0, 3.0});
  EXPECT_EQ(task.damping(), 3.0);
  task.set_gains(TaskGains{1.0, 16.0, -0.5});
  EXPECT_DOUBLE_EQ(task.damping(), 8.0);
  task.set_gains(TaskGains{1.0, 0.0, -1.0});
  EXPECT_EQ(task.damping(), 0.0);
}

TEST(TaskGains, OutOfRangeGainsAndTargetsAreRejected) {
  plants::SimbodyRobotModel model(test::arm7_tree());
  const double nan = std::nan("");
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  EXPECT_EQ(parameter_of([&] { PostureTask(model, zero, TaskGains{-1.0, 1.0, 1.0}); }), "weight");
  EXPECT_EQ(parameter_of([&] { PostureTask(model, zero, TaskGains{1.0, nan, 1.0}); }), "stiffness");
  EXPECT_EQ(parameter_of([&] {
              PostureTask(model, zero, TaskGains{1.0, -2.0, 1.0});
            }),
            "stiffness");
  EXPECT_EQ(parameter_of([&] { PostureTask(model, zero, TaskGains{1.0, 1.0, nan}); }), "damping");
  EXPECT_EQ(parameter_of([&] { PostureTask(model, Eigen::VectorXd::Zero(6), TaskGains{}); }),
            "target");
  EXPECT_EQ(parameter_of([&] {
              FramePositionTask(model, "no_such_frame", Eigen::Vector3d::Zero(), TaskGains{});
            }),
            "frame");
  Eigen::Matrix3d not_rotation = Eigen::Matrix3d::Identity();
  not_rotation(0, 0) = -1;  // a reflection
  EXPECT_EQ(parameter_of([&] { FrameOrientationTask(model, "tool0", not_rotation, TaskGains{}); }),
            "target");
}

}  // namespace
}  // namespace odilab::controller
