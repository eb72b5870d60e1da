// TaskSpaceController: the QP of eq. 14 as assembled, checked against the model directly (a
// second SimbodyRobotModel) and the KKT conditions; closed forms; the fallback and its dump;
// position output; warm start by row identity; allocations per tick; timing.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <random>
#include <vector>

#include "controller_support.hpp"
#include "odilab/analysis/formulations.hpp"
#include "odilab/controller/qp/kkt.hpp"
#include "odilab/controller/qp/solver.hpp"
#include "odilab/controller/qp/text_format.hpp"
#include "odilab/controller/task_space_controller.hpp"
#include "odilab/controller/tasks/com_task.hpp"
#include "odilab/controller/tasks/frame_orientation_task.hpp"
#include "odilab/controller/tasks/frame_position_task.hpp"
#include "odilab/controller/tasks/posture_task.hpp"
#include "replay_model.hpp"

// A malloc interposer (as in test_qp_no_malloc.cpp): counts heap allocations while `counting`
// is on, Eigen's included (they do not go through operator new). Not with sanitizers, which
// replace malloc themselves.
#if defined(__SANITIZE_ADDRESS__)
#define ODILAB_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ODILAB_TEST_SANITIZED 1
#endif
#endif

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

#ifndef ODILAB_TEST_SANITIZED
extern "C" {
// glibc's own allocator entry points, which the interposer forwards to: reserved names by
// definition, declared here because glibc has no header for them.
// NOLINTBEGIN(bugprone-reserved-identifier)
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
// NOLINTEND(bugprone-reserved-identifier)

static void count_allocation() {
  if (counting.load(std::memory_order_relaxed)) {
    allocations.fetch_add(1, std::memory_order_relaxed);
  }
}
void* malloc(std::size_t size) {
  count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* pointer, std::size_t size) {
  count_allocation();
  return __libc_realloc(pointer, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** pointer, std::size_t alignment, std::size_t size) {
  count_allocation();
  *pointer = __libc_memalign(alignment, size);
  return *pointer != nullptr ? 0 : 12;
}
}
#endif

namespace odilab::controller {
namespace {

using test::JointRows;
using test::parameter_of;
constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Matrix3d skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d s;
  s << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return s;
}

/// A bound whose acceleration is `jump` while t is in [from, to), else 0 (value fixed).
BoundFunction bound_with_acceleration(double value, double jump, double from, double to) {
  return [=](double t) { return BoundSignal{value, 0.0, (t >= from && t < to) ? jump : 0.0}; };
}

using analysis::FormulationKind;
using analysis::FormulationParameters;

FormulationParameters formulation(FormulationKind kind) {
  switch (kind) {
    case FormulationKind::kAdaptiveOdi: {
      analysis::AdaptiveOdiParameters p;
      p.h_d = 0.3;  // rad: several joint rows active in random states
      p.xi = 1.5;
      return p;
    }
    case FormulationKind::kVelocityDamper: {
      analysis::VelocityDamperParameters p;
      p.h_i = kInf;  // always active
      p.alpha = 2.0;
      return p;
    }
    case FormulationKind::kExponentialCbf:
      return analysis::ExponentialCbfParameters{5.0, 5.0, kInf};
    case FormulationKind::kVelocityOdi:
      return analysis::VelocityOdiParameters{10.0};
    default:
      ADD_FAILURE() << "formulation not covered by the test";
      return analysis::VelocityOdiParameters{10.0};
  }
}

/// The second path for a row's lower side: the analysis formulation class of the parameters on
/// the state the documentation prescribes (docs/controller.md), fresh (first tick after a
/// reset).
struct ExpectedRow {
  bool active;
  double lower;
};
ExpectedRow expected_row(const FormulationParameters& f, RowKind kind, const RowEvaluation& row,
                         double t) {
  analysis::ConstraintState s;
  s.t = t;
  s.hd = row.rate;
  if (kind == RowKind::kVelocity) {
    s.h = 0;
    s.bound_rate = row.bound.value;
    const analysis::RowBound b =
        analysis::VelocityOdiFormulation(std::get<analysis::VelocityOdiParameters>(f)).update(s);
    return {b.active, b.hdd_min + row.bound.rate - row.drift};
  }
  s.h = row.value - row.bound.value;
  s.bound_rate = row.bound.rate;
  analysis::RowBound b;
  if (const auto* a = std::get_if<analysis::AdaptiveOdiParameters>(&f)) {
    b = analysis::AdaptiveOdiFormulation(*a).update(s);
  } else if (const auto* d = std::get_if<analysis::VelocityDamperParameters>(&f)) {
    b = analysis::VelocityDamperFormulation(*d).update(s);
  } else if (const auto* e = std::get_if<analysis::ExponentialCbfParameters>(&f)) {
    b = analysis::ExponentialCbfFormulation(*e).update(s);
  } else {
    ADD_FAILURE() << "formulation not covered by the test";
  }
  return {b.active, b.hdd_min + row.bound.acceleration - row.drift};
}

/// The constraints of the assembly tests, with the formulation each was added with.
struct AddedConstraint {
  Constraint* constraint;
  FormulationParameters formulation;
};

/// Joint position rows (lower and upper bound of every joint, adaptive ODI) and velocity rows
/// (velocity ODI), as hand-written rows of JointRows.
std::vector<AddedConstraint> add_joint_rows(TaskSpaceController& controller,
                                            const core::RobotModel& model) {
  std::vector<JointRows::Row> position, velocity;
  for (std::size_t j = 0; j < model.joints().size(); ++j) {
    const core::JointInfo& joint = model.joints()[j];
    const int i = static_cast<int>(j);
    if (std::isfinite(joint.lower)) {
      position.push_back({i, 1.0, constant_bound(joint.lower)});
      position.push_back({i, -1.0, constant_bound(-joint.upper)});
    }
    if (std::isfinite(joint.velocity_limit)) {
      velocity.push_back({i, 1.0, constant_bound(-joint.velocity_limit)});
      velocity.push_back({i, -1.0, constant_bound(-joint.velocity_limit)});
    }
  }
  std::vector<AddedConstraint> added;
  const FormulationParameters adaptive = formulation(FormulationKind::kAdaptiveOdi);
  const FormulationParameters odi = formulation(FormulationKind::kVelocityOdi);
  added.push_back(
      {&controller.add_constraint(
           std::make_unique<JointRows>(model, position, RowKind::kPosition, "qpos"), adaptive),
       adaptive});
  added.push_back(
      {&controller.add_constraint(
           std::make_unique<JointRows>(model, velocity, RowKind::kVelocity, "qvel"), odi),
       odi});
  return added;
}

/// Largest violation of the active rows, relative to max(1, |lower|), recomputed on `truth`
/// (a second model at the same state) from the constraints and fresh formulations; also
/// checks that the controller's records and QP rows agree with them.
double row_violation(const TaskSpaceController& controller,
                     const std::vector<AddedConstraint>& added, core::RobotModel& truth,
                     const Eigen::VectorXd& vdot, double t) {
  double worst = 0;
  int active = 0;
  for (std::size_t c = 0; c < added.size(); ++c) {
    Constraint& constraint = *added[c].constraint;
    std::vector<RowEvaluation> rows(static_cast<std::size_t>(constraint.size()));
    for (RowEvaluation& row : rows) {
      row.jacobian.setZero(truth.nv());
    }
    constraint.evaluate(truth, t, rows);
    const std::span<const RowRecord> records = controller.rows(static_cast<int>(c));
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const ExpectedRow expected =
          expected_row(added[c].formulation, constraint.kind(), rows[r], t);
      EXPECT_EQ(records[r].active, expected.active) << constraint.name() << " row " << r;
      if (expected.active) {
        ++active;
        const double value = rows[r].jacobian.dot(vdot);
        worst = std::max(worst, (expected.lower - value) / std::max(1.0, std::abs(expected.lower)));
      }
    }
  }
  EXPECT_EQ(controller.last_problem().num_rows(), active);
  EXPECT_EQ(controller.output().active_rows, active);
  return worst;
}

/// Largest |tau_j| beyond the effort limit (0 when all are within).
double torque_excess(const core::RobotModel& model, const Eigen::VectorXd& tau) {
  double worst = 0;
  for (std::size_t j = 0; j < model.joints().size(); ++j) {
    const double limit = model.joints()[j].effort_limit;
    worst = std::max(worst, std::abs(tau(static_cast<Eigen::Index>(j))) - limit);
  }
  return std::max(worst, 0.0);
}

TEST(TaskSpaceControllerAssembly, FixedBaseArmSatisfiesDynamicsAndRows) {
  plants::SimbodyRobotModel model(test::arm7_tree()), truth(test::arm7_tree());
  std::mt19937 rng(7);
  ControllerSettings settings;
  TaskSpaceController controller(model, settings);
  auto& posture = controller.add_task(
      std::make_unique<PostureTask>(model, Eigen::VectorXd::Zero(7), TaskGains{1.0, 20.0, -1.0}));
  auto& position = controller.add_task(std::make_unique<FramePositionTask>(
      model, "tool0", Eigen::Vector3d(0.3, 0.2, 0.5), TaskGains{10.0, 50.0, -1.0}));
  controller.add_task(std::make_unique<FrameOrientationTask>(
      model, "tool0", Eigen::Matrix3d::Identity(), TaskGains{1.0, 30.0, -1.0}));
  std::vector<AddedConstraint> added = add_joint_rows(controller, model);
  // tool0 height >= (its height at the state) - 2 cm: a row with drift, close to binding.
  double height_bound = 0;
  const BoundFunction height = [&height_bound](double) { return BoundSignal{height_bound, 0, 0}; };
  const FormulationParameters cbf = formulation(FormulationKind::kExponentialCbf);
  added.push_back({&controller.add_constraint(
                       std::make_unique<test::FrameHeightRow>(model, "tool0", height), cbf),
                   cbf});
  // Joint rows with the velocity damper (always active), 0.5 rad beyond the joint limits:
  // h >= 0.5 so that the random velocities (|qd| <= 1) keep them feasible.
  const std::vector<core::JointInfo>& joints = model.joints();
  std::vector<JointRows::Row> damped{{2, 1.0, constant_bound(joints[2].lower - 0.5)},
                                     {4, -1.0, constant_bound(-joints[4].upper - 0.5)}};
  const FormulationParameters damper = formulation(FormulationKind::kVelocityDamper);
  added.push_back(
      {&controller.add_constraint(std::make_unique<JointRows>(model, damped), damper), damper});
  EXPECT_EQ(controller.num_variables(), 14);
  double eom = 0, rows = 0, kkt = 0;
  int with_active_position_rows = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::VectorXd q = test::random_configuration(model, rng, 0.95);
    const Eigen::VectorXd v = test::random_velocity(model, rng, 1.0);
    truth.set_state(q, v);
    height_bound = truth.frame_pose(truth.frame_index("tool0")).translation().z() - 0.02;
    controller.reset();
    const double t = 0.005 * trial;
    const ControllerOutput& out = controller.update(t, q, v);
    ASSERT_EQ(out.status, qp::Status::Optimal) << "trial " << trial;
    EXPECT_FALSE(out.fallback);
    truth.set_state(q, v);
    Eigen::MatrixXd M(7, 7);
    Eigen::VectorXd N(7);
    truth.mass_matrix(M);
    truth.bias_forces(N);
    eom = std::max(eom, (M * out.vdot + N - out.tau).lpNorm<Eigen::Infinity>() /
                            std::max(1.0, N.lpNorm<Eigen::Infinity>()));  // eq. 1
    rows = std::max(rows, row_violation(controller, added, truth, out.vdot, t));
    EXPECT_LE(torque_excess(model, out.tau), 1e-9);  // eq. 3
    kkt =
        std::max(kkt, qp::kkt_residuals(controller.last_problem(), controller.last_result()).max());
    EXPECT_EQ(out.beta.size(), 0);
    with_active_position_rows += std::any_of(controller.rows(0).begin(), controller.rows(0).end(),
                                             [](const RowRecord& r) { return r.active; });
    EXPECT_NEAR(controller.task_error(0), (q).norm(), 1e-12);  // posture target 0
  }
  EXPECT_LE(eom, 1e-9);
  EXPECT_LE(rows, 1e-9);
  EXPECT_LE(kkt, 1e-8);
  EXPECT_GE(with_active_position_rows, 10);  // the joint rows did take part
  EXPECT_EQ(posture.name(), "posture");
  EXPECT_EQ(position.name(), "position_tool0");
  std::cout << "arm7: EoM residual " << eom << ", row violation " << rows << ", KKT " << kkt
            << ", ticks with joint rows active " << with_active_position_rows << "/30\n";
  RecordProperty("eom_residual", test::scientific(eom));
  RecordProperty("row_violation", test::scientific(rows));
  RecordProperty("kkt", test::scientific(kkt));
}

/// Four corners of a 0.2 m x 0.1 m sole 0.1 m below the ankle frame.
Contact foot(const std::string& frame) {
  Contact c;
  c.frame = frame;
  for (const double x : {-0.08, 0.12}) {
    for (const double y : {-0.05, 0.05}) {
      c.points.emplace_back(x, y, -0.1);
    }
  }
  c.friction = 0.6;
  c.generators = 4;
  c.gamma = 10.0;
  return c;
}

TEST(TaskSpaceControllerAssembly, FloatingBaseHumanoidWithTwoFootContacts) {
  plants::SimbodyRobotModel model(test::jvrc1_tree()), truth(test::jvrc1_tree());
  std::mt19937 rng(11);
  ControllerSettings settings;
  TaskSpaceController controller(model, settings);
  const int nj = static_cast<int>(model.joints().size());
  controller.add_task(
      std::make_unique<PostureTask>(model, Eigen::VectorXd::Zero(nj), TaskGains{1.0, 10.0, -1.0}));
  controller.add_task(std::make_unique<ComTask>(model, Eigen::Vector3d(0.02, 0.0, 0.75),
                                                TaskGains{100.0, 20.0, -1.0}));
  const std::vector<AddedConstraint> added = add_joint_rows(controller, model);
  const std::vector<Contact> feet{foot("R_ANKLE_P_S"), foot("L_ANKLE_P_S")};
  for (const Contact& c : feet) {
    controller.add_contact(c);
  }
  EXPECT_EQ(controller.num_variables(), model.nv() + nj + 2 * 4 * 4);
  double eom = 0, rows = 0, kkt = 0, contact = 0, cone = 0, beta_min = 0;
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q = test::random_configuration(model, rng, 0.1);
    std::uniform_real_distribution<double> tilt(-0.05, 0.05);
    q.head<4>() = Eigen::Vector4d(1.0, tilt(rng), tilt(rng), 0.0).normalized();  // nearly upright
    const Eigen::VectorXd v = test::random_velocity(model, rng, 0.3);
    controller.reset();
    const double t = 0.005 * trial;
    const ControllerOutput& out = controller.update(t, q, v);
    ASSERT_EQ(out.status, qp::Status::Optimal) << "trial " << trial;
    truth.set_state(q, v);
    Eigen::MatrixXd M(model.nv(), model.nv());
    Eigen::VectorXd N(model.nv());
    truth.mass_matrix(M);
    truth.bias_forces(N);
    // eq. 1: M vdot + N = S' tau + sum_p J_p' f_p, J_p the point Jacobian built here.
    Eigen::VectorXd residual = M * out.vdot + N;
    for (int j = 0; j < nj; ++j) {
      residual(model.joints()[static_cast<std::size_t>(j)].v_index) -= out.tau(j);
    }
    int point = 0;
    for (const Contact& c : feet) {
      const int frame = truth.frame_index(c.frame);
      core::Matrix6Xd J(6, model.nv());
      truth.frame_jacobian(frame, J);
      // Xdd + gamma Xd = 0 at the contact frame.
      const core::Vector6d xdd = J * out.vdot + truth.frame_jacobian_drift(frame);
      const core::Vector6d xd = truth.frame_velocity(frame);
      contact = std::max(contact, (xdd + c.gamma * xd).lpNorm<Eigen::Infinity>() /
                                      std::max(1.0, xdd.lpNorm<Eigen::Infinity>()));
      const Eigen::Matrix3d R = truth.frame_pose(frame).linear();
      for (const Eigen::Vector3d& p : c.points) {
        const Eigen::Vector3d f = out.contact_forces.segment<3>(3 * Eigen::Index{point++});
        const Eigen::Matrix3Xd Jp = J.bottomRows<3>() - skew(R * p) * J.topRows<3>();
        residual -= Jp.transpose() * f;
        // eq. 2: inside the Coulomb cone around n = z.
        const double fn = f.z();
        cone = std::max({cone, -fn, f.head<2>().norm() - c.friction * fn});
      }
    }
    eom = std::max(eom, residual.lpNorm<Eigen::Infinity>() / N.lpNorm<Eigen::Infinity>());
    rows = std::max(rows, row_violation(controller, added, truth, out.vdot, t));
    EXPECT_LE(torque_excess(model, out.tau), 1e-9);
    // beta >= 0 as the solver holds bounds: to its primal tolerance (1e-10).
    EXPECT_GE(out.beta.minCoeff(), -settings.qp.primal_tolerance);
    beta_min = std::min(beta_min, out.beta.minCoeff());
    EXPECT_GT(out.contact_forces.sum(), 0.0);
    kkt =
        std::max(kkt, qp::kkt_residuals(controller.last_problem(), controller.last_result()).max());
  }
  EXPECT_LE(eom, 1e-9);
  EXPECT_LE(rows, 1e-9);
  EXPECT_LE(contact, 1e-9);
  EXPECT_LE(cone, 1e-9);
  EXPECT_LE(kkt, 1e-8);
  std::cout << "jvrc1: EoM residual " << eom << ", row violation " << rows << ", contact "
            << contact << ", cone " << cone << ", min beta " << beta_min << ", KKT " << kkt << "\n";
  RecordProperty("eom_residual", test::scientific(eom));
  RecordProperty("contact_residual", test::scientific(contact));
  RecordProperty("kkt", test::scientific(kkt));
}

TEST(TaskSpaceControllerAssembly, SinglePostureTaskGivesTheWeightedLeastSquaresAcceleration) {
  plants::SimbodyRobotModel model(test::arm7_tree()), truth(test::arm7_tree());
  std::mt19937 rng(3);
  for (const double eps : {1e-6, 1e-10}) {
    ControllerSettings settings;
    settings.regularization = eps;
    settings.torque_limits = false;
    TaskSpaceController controller(model, settings);
    const double w = 2.0, kp = 30.0, kd = 4.0;
    const Eigen::VectorXd target = test::random_configuration(model, rng, 0.5);
    controller.add_task(std::make_unique<PostureTask>(model, target, TaskGains{w, kp, kd}));
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = test::random_configuration(model, rng, 0.9);
      const Eigen::VectorXd v = test::random_velocity(model, rng, 1.0);
      const ControllerOutput& out = controller.update(0.0, q, v);
      ASSERT_EQ(out.status, qp::Status::Optimal);
      truth.set_state(q, v);
      Eigen::MatrixXd M(7, 7);
      Eigen::VectorXd N(7);
      truth.mass_matrix(M);
      truth.bias_forces(N);
      const Eigen::VectorXd xdd = kp * (target - q) - kd * v;  // eq. 12
      // min w |vdot - xdd|^2 + eps (|vdot|^2 + |M vdot + N|^2) (tau eliminated):
      const Eigen::MatrixXd A =
          (w + eps) * Eigen::MatrixXd::Identity(7, 7) + eps * M.transpose() * M;
      const Eigen::VectorXd exact = A.ldlt().solve(w * xdd - eps * M.transpose() * N);
      // With eps = 1e-10 the torque weights fall below the Cholesky pivot floor, so the QP
      // is solved by proximal iterations that stop at a scaled KKT residual of 1e-8 and the
      // error is of that order (up to 3.0e-8 relative over 200 trials, with either kernel
      // build); with eps = 1e-6 H is definite and the error is rounding (below 1e-15).
      const double relative_tolerance = eps < 1e-9 ? 1e-7 : 1e-9;
      EXPECT_LT((out.vdot - exact).norm(), relative_tolerance * (1 + exact.norm()));
      if (eps < 1e-9) {
        EXPECT_LT((out.vdot - xdd).lpNorm<Eigen::Infinity>(), 1e-5);
      }
    }
  }
}

TEST(TaskSpaceControllerAssembly, SeveralTasksGiveTheNormalEquationsOfTheWeightedCost) {
  plants::SimbodyRobotModel model(test::arm7_tree()), truth(test::arm7_tree());
  std::mt19937 rng(17);
  ControllerSettings settings;
  settings.torque_limits = false;
  const double eps = settings.regularization;
  TaskSpaceController controller(model, settings);
  controller.add_task(std::make_unique<PostureTask>(model, Eigen::VectorXd::Constant(7, 0.2),
                                                    TaskGains{0.5, 20.0, -1.0}));
  controller.add_task(
      std::make_unique<FramePositionTask>(model, "tool0", Eigen::Vector3d(0.3, -0.2, 0.5),
                                          TaskGains{10.0, 40.0, 3.0}, Eigen::Vector3d(0, 0, 0.05)));
  controller.add_task(std::make_unique<FrameOrientationTask>(
      model, "link6", Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix(),
      TaskGains{3.0, 30.0, -1.0}));
  controller.add_task(std::make_unique<ComTask>(model, Eigen::Vector3d(0.05, 0.0, 0.4),
                                                TaskGains{2.0, 10.0, -1.0}));
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = test::random_configuration(model, rng, 0.9);
    const Eigen::VectorXd v = test::random_velocity(model, rng, 1.0);
    const ControllerOutput& out = controller.update(0.0, q, v);
    ASSERT_EQ(out.status, qp::Status::Optimal);
    EXPECT_EQ(controller.last_problem().H, controller.last_problem().H.transpose());
    truth.set_state(q, v);
    Eigen::MatrixXd M(7, 7);
    Eigen::VectorXd N(7);
    truth.mass_matrix(M);
    truth.bias_forces(N);
    // min sum_i w_i |J_i vdot + drift_i - xdd*_i|^2 + eps (|vdot|^2 + |M vdot + N|^2):
    Eigen::MatrixXd A = eps * (Eigen::MatrixXd::Identity(7, 7) + M.transpose() * M);
    Eigen::VectorXd b = -eps * M.transpose() * N;
    for (const auto& task : controller.tasks()) {
      TaskEvaluation e;
      e.resize(task->dimension(), 7);
      task->evaluate(truth, e);
      const Eigen::VectorXd xdd = task->stiffness() * e.error - task->damping() * e.jacobian * v;
      A += task->weight() * e.jacobian.transpose() * e.jacobian;
      b += task->weight() * e.jacobian.transpose() * (xdd - e.drift);
    }
    const Eigen::VectorXd exact = A.ldlt().solve(b);
    EXPECT_LT((out.vdot - exact).norm(), 1e-9 * (1 + exact.norm())) << "trial " << trial;
    EXPECT_LT((out.tau - (M * exact + N)).norm(), 1e-9 * (1 + N.norm()));
  }
}

/// A controller on arm7 whose joint2 rows ask qdd >= 50 and -qdd >= 50 in t in [0.004, 0.006)
/// (two contradicting rows: infeasible whatever the torque limits), otherwise feasible.
struct InfeasibleSetup {
  explicit InfeasibleSetup(const ControllerSettings& settings)
      : model(test::arm7_tree()), controller(model, settings) {
    controller.add_task(std::make_unique<PostureTask>(model, Eigen::VectorXd::Constant(7, 0.3),
                                                      TaskGains{1.0, 20.0, -1.0}));
    std::vector<JointRows::Row> rows{{1, 1.0, bound_with_acceleration(-3.0, 50.0, 0.004, 0.006)},
                                     {1, -1.0, bound_with_acceleration(-3.0, 50.0, 0.004, 0.006)}};
    const FormulationParameters cbf = analysis::ExponentialCbfParameters{1.0, 1.0, kInf};
    controller.add_constraint(std::make_unique<JointRows>(model, rows), cbf);
  }
  plants::SimbodyRobotModel model;
  TaskSpaceController controller;
};

std::filesystem::path fresh_folder(const std::string& name) {
  std::filesystem::path folder =
      std::filesystem::path(ODILAB_BINARY_DIR) / "test_output" / "controller" / name;
  std::filesystem::remove_all(folder);
  return folder;
}

TEST(TaskSpaceControllerFallback, InfeasibleTickIsRecordedDumpedAndTheNextTickSolves) {
  ControllerSettings settings;
  settings.dump_folder = fresh_folder("fallback");
  settings.fallback_decay = 0.5;
  InfeasibleSetup setup(settings);
  TaskSpaceController& controller = setup.controller;
  plants::SimbodyRobotModel truth(test::arm7_tree());
  std::mt19937 rng(5);
  const Eigen::VectorXd q = test::random_configuration(setup.model, rng, 0.5);
  const Eigen::VectorXd v = test::random_velocity(setup.model, rng, 0.5);

  const ControllerOutput first = controller.update(0.0, q, v);
  ASSERT_EQ(first.status, qp::Status::Optimal);
  EXPECT_TRUE(first.dump_path.empty());

  const ControllerOutput& failed = controller.update(0.005, q, v);
  EXPECT_EQ(failed.status, qp::Status::Infeasible);
  EXPECT_TRUE(failed.fallback);
  // Its two rows contradict each other whatever the torques: the certificate names them alone.
  EXPECT_EQ(failed.conflict, std::vector<std::string>{"joint_rows"});
  EXPECT_EQ(failed.vdot, 0.5 * first.vdot);  // fallback_decay * previous vdot
  truth.set_state(q, v);
  Eigen::MatrixXd M(7, 7);
  Eigen::VectorXd N(7);
  truth.mass_matrix(M);
  truth.bias_forces(N);
  Eigen::VectorXd tau = M * failed.vdot + N;
  for (int j = 0; j < 7; ++j) {
    const double limit = setup.model.joints()[static_cast<std::size_t>(j)].effort_limit;
    tau(j) = std::clamp(tau(j), -limit, limit);
  }
  EXPECT_LT((failed.tau - tau).norm(), 1e-9 * N.norm());
  EXPECT_EQ(failed.command, failed.tau);
  const std::filesystem::path dump = settings.dump_folder / "qp_tick_000001.txt";
  EXPECT_EQ(failed.dump_path, dump.string());
  ASSERT_TRUE(std::filesystem::exists(dump));
  EXPECT_FALSE(std::filesystem::exists(dump.string() + ".tmp"));
  const qp::TextProblem read = qp::read_text_problem_file(dump.string());
  const qp::Problem& p = controller.last_problem();
  EXPECT_EQ(read.name, "qp_tick_000001");
  EXPECT_EQ(read.problem.num_variables(), p.num_variables());
  EXPECT_EQ(read.problem.num_equalities(), p.num_equalities());
  EXPECT_EQ(read.problem.num_rows(), p.num_rows());
  EXPECT_EQ(read.problem.H, p.H);  // %.17g reads back bit for bit
  EXPECT_EQ(read.problem.C, p.C);
  EXPECT_EQ(read.problem.l, p.l);
  EXPECT_EQ(read.problem.b_eq, p.b_eq);
  qp::Solver solver;
  EXPECT_EQ(solver.solve(read.problem).status, qp::Status::Infeasible);  // the same QP

  const ControllerOutput& next = controller.update(0.010, q, v);
  EXPECT_EQ(next.status, qp::Status::Optimal);
  EXPECT_FALSE(next.fallback);
  EXPECT_TRUE(next.dump_path.empty());
  EXPECT_TRUE(next.conflict.empty());
}

TEST(TaskSpaceControllerFallback, TheConflictNamesTheConstraintsThatContradictAndNoOther) {
  // joint2 must accelerate at >= 50 rad/s^2 (`push`) and at <= -50 (`pull`) in [0.004, 0.006);
  // `calm` (joint4's acceleration >= -1) and the torque limits (off) take no part.
  plants::SimbodyRobotModel model(test::arm7_tree());
  ControllerSettings settings;
  settings.torque_limits = false;
  TaskSpaceController controller(model, settings);
  controller.add_task(std::make_unique<PostureTask>(model, Eigen::VectorXd::Constant(7, 0.3),
                                                    TaskGains{1.0, 20.0, -1.0}));
  const FormulationParameters cbf = analysis::ExponentialCbfParameters{1.0, 1.0, kInf};
  const auto add = [&](const char* name, int joint, double sign, double acceleration) {
    controller.add_constraint(
        std::make_unique<JointRows>(
            model,
            std::vector<JointRows::Row>{
                {joint, sign, bound_with_acceleration(-3.0, acceleration, 0.004, 0.006)}},
            RowKind::kPosition, name),
        cbf);
  };
  add("calm", 3, 1.0, -1.0);
  add("push", 1, 1.0, 50.0);
  add("pull", 1, -1.0, 50.0);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(7, 0.2);
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(7);
  EXPECT_TRUE(controller.update(0.0, q, v).conflict.empty());
  const ControllerOutput& out = controller.update(0.005, q, v);
  ASSERT_EQ(out.status, qp::Status::Infeasible);
  EXPECT_EQ(out.conflict, (std::vector<std::string>{"push", "pull"}));
}

TEST(TaskSpaceControllerFallback, FloatingBaseTorquesBalanceTheBaseRowsWithContactWrenches) {
  plants::SimbodyRobotModel model(test::jvrc1_tree()), truth(test::jvrc1_tree());
  ControllerSettings settings;
  settings.torque_limits = false;  // no clipping: the torques are the least-squares ones
  TaskSpaceController controller(model, settings);
  const int nj = static_cast<int>(model.joints().size());
  controller.add_task(
      std::make_unique<PostureTask>(model, Eigen::VectorXd::Zero(nj), TaskGains{1.0, 10.0, -1.0}));
  const std::vector<Contact> feet{foot("R_ANKLE_P_S"), foot("L_ANKLE_P_S")};
  for (const Contact& c : feet) {
    controller.add_contact(c);
  }
  std::vector<JointRows::Row> rows{{5, 1.0, bound_with_acceleration(-3.0, 50.0, 0.004, 0.006)},
                                   {5, -1.0, bound_with_acceleration(-3.0, 50.0, 0.004, 0.006)}};
  const FormulationParameters cbf = analysis::ExponentialCbfParameters{1.0, 1.0, kInf};
  controller.add_constraint(std::make_unique<JointRows>(model, rows), cbf);
  std::mt19937 rng(13);
  Eigen::VectorXd q = test::random_configuration(model, rng, 0.1);
  q.head<4>() = Eigen::Vector4d(1, 0, 0, 0);
  const Eigen::VectorXd v = test::random_velocity(model, rng, 0.2);
  const Eigen::VectorXd first = controller.update(0.0, q, v).vdot;
  const ControllerOutput& out = controller.update(0.005, q, v);
  ASSERT_EQ(out.status, qp::Status::Infeasible);
  EXPECT_EQ(out.vdot, settings.fallback_decay * first);
  EXPECT_EQ(out.beta, Eigen::VectorXd::Zero(out.beta.size()));
  // Truth: r = M vdot + N; contact wrenches f = pinv(A) r_base with A = J_c,base' (6 x 12),
  // by a complete orthogonal decomposition; tau_j = (r - J_c' f)_j.
  truth.set_state(q, v);
  const int nv = model.nv();
  Eigen::MatrixXd M(nv, nv), Jc(12, nv);
  Eigen::VectorXd N(nv);
  truth.mass_matrix(M);
  truth.bias_forces(N);
  for (int c = 0; c < 2; ++c) {
    core::Matrix6Xd J(6, nv);
    truth.frame_jacobian(truth.frame_index(feet[static_cast<std::size_t>(c)].frame), J);
    Jc.middleRows<6>(6 * Eigen::Index{c}) = J;
  }
  const Eigen::VectorXd r = M * out.vdot + N;
  const Eigen::MatrixXd A = Jc.leftCols<6>().transpose();
  const Eigen::VectorXd f = A.completeOrthogonalDecomposition().solve(r.head<6>());
  const Eigen::VectorXd balanced = r - Jc.transpose() * f;
  EXPECT_LT(balanced.head<6>().norm(), 1e-9 * r.norm());  // the base rows hold
  for (int j = 0; j < nj; ++j) {
    const int iv = model.joints()[static_cast<std::size_t>(j)].v_index;
    EXPECT_NEAR(out.tau(j), balanced(iv), 1e-9 * r.norm());
  }
  EXPECT_EQ(controller.update(0.010, q, v).status, qp::Status::Optimal);
}

TEST(TaskSpaceControllerFallback, HugeRowAgainstTorqueLimitsIsInfeasible) {
  plants::SimbodyRobotModel model(test::arm7_tree());
  ControllerSettings settings;
  TaskSpaceController controller(model, settings);
  controller.add_task(std::make_unique<PostureTask>(model, Eigen::VectorXd::Zero(7), TaskGains{}));
  const FormulationParameters cbf = formulation(FormulationKind::kExponentialCbf);
  controller.add_constraint(
      std::make_unique<JointRows>(
          model,
          std::vector<JointRows::Row>{{1, 1.0, bound_with_acceleration(-3.0, 1e6, 0.0, 1.0)}}),
      cbf);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(7), v = Eigen::VectorXd::Zero(7);
  EXPECT_EQ(controller.update(0.5, q, v).status, qp::Status::Infeasible);
  EXPECT_TRUE(controller.output().dump_path.empty());  // no dump folder
  // The row and the torque bounds conflict.
  EXPECT_EQ(controller.output().conflict,
            (std::vector<std::string>{"joint_rows", "torque_limits"}));
  EXPECT_EQ(controller.update(1.0, q, v).status, qp::Status::Optimal);
  // Without torque limits the same row is feasible.
  settings.torque_limits = false;
  TaskSpaceController unlimited(model, settings);
  unlimited.add_constraint(
      std::make_unique<JointRows>(
          model,
          std::vector<JointRows::Row>{{1, 1.0, bound_with_acceleration(-3.0, 1e6, 0.0, 1.0)}}),
      cbf);
  EXPECT_EQ(unlimited.update(0.5, q, v).status, qp::Status::Optimal);
  // The row: qdd >= -(p1 + p2) qd - p1 p2 (q + 3) + 1e6 = 1e6 - 75 at q = qd = 0.
  EXPECT_NEAR(unlimited.output().vdot(1), 1e6 - 75.0, 1e-6);
}

TEST(TaskSpaceControllerFallback, AtMostMaxDumpsFilesAreWritten) {
  ControllerSettings settings;
  settings.dump_folder = fresh_folder("max_dumps");
  settings.max_dumps = 1;
  InfeasibleSetup setup(settings);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(7), v = Eigen::VectorXd::Zero(7);
  EXPECT_FALSE(setup.controller.update(0.0040, q, v).dump_path.empty());
  EXPECT_TRUE(setup.controller.update(0.0045, q, v).fallback);
  EXPECT_TRUE(setup.controller.output().dump_path.empty());
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(settings.dump_folder),
                          std::filesystem::directory_iterator{}),
            1);
  // The decay applies tick after tick while the QP keeps failing, from zero here.
  EXPECT_EQ(setup.controller.output().vdot, Eigen::VectorXd::Zero(7));
}

TEST(TaskSpaceControllerOutput, PositionCommandIntegratesTheMeasuredState) {
  plants::SimbodyRobotModel model(test::jvrc1_tree());
  ControllerSettings settings;
  settings.output = OutputMode::kPosition;
  settings.dt_s = 0.005;
  TaskSpaceController controller(model, settings);
  const int nj = static_cast<int>(model.joints().size());
  controller.add_task(std::make_unique<PostureTask>(model, Eigen::VectorXd::Constant(nj, 0.1),
                                                    TaskGains{1.0, 10.0, -1.0}));
  controller.add_contact(foot("R_ANKLE_P_S"));
  controller.add_contact(foot("L_ANKLE_P_S"));
  std::mt19937 rng(9);
  Eigen::VectorXd q = test::random_configuration(model, rng, 0.1);
  q.head<4>() = Eigen::Vector4d(1, 0, 0, 0);
  const Eigen::VectorXd v = test::random_velocity(model, rng, 0.2);
  const ControllerOutput& out = controller.update(0.0, q, v);
  ASSERT_EQ(out.status, qp::Status::Optimal);
  const double dt = 0.005;
  for (int j = 0; j < nj; ++j) {
    const core::JointInfo& joint = model.joints()[static_cast<std::size_t>(j)];
    EXPECT_EQ(joint.q_index, joint.v_index + 1);  // floating base: the quaternion's 4th entry
    const double vdot = out.vdot(joint.v_index);
    EXPECT_NEAR(out.command(j), q(joint.q_index) + dt * v(joint.v_index) + 0.5 * dt * dt * vdot,
                1e-15);
    EXPECT_NEAR(out.v_star(j), v(joint.v_index) + dt * vdot, 1e-15);
  }
}

TEST(TaskSpaceControllerWarmStart, SolutionsEqualColdSolvesAsRowsComeAndGo) {
  plants::SimbodyRobotModel model(test::arm7_tree());
  ControllerSettings settings;
  TaskSpaceController controller(model, settings);
  controller.add_task(
      std::make_unique<PostureTask>(model, Eigen::VectorXd::Zero(7), TaskGains{1.0, 20.0, -1.0}));
  controller.add_task(std::make_unique<FramePositionTask>(
      model, "tool0", Eigen::Vector3d(0.2, 0.3, 0.6), TaskGains{10.0, 40.0, -1.0}));
  add_joint_rows(controller, model);
  qp::Solver cold;
  int changes = 0, previous_rows = -1;
  long warm_iterations = 0, cold_iterations = 0;
  double worst = 0;
  for (int k = 0; k < 400; ++k) {
    const double t = 0.005 * k;
    Eigen::VectorXd q(7), v(7);
    for (int j = 0; j < 7; ++j) {
      const core::JointInfo& joint = model.joints()[static_cast<std::size_t>(j)];
      const double amplitude = 0.5 * (joint.upper - joint.lower) * 0.95;
      const double w = 1.0 + 0.3 * j;
      q(j) = 0.5 * (joint.upper + joint.lower) + amplitude * std::sin(w * t + j);
      v(j) = amplitude * w * std::cos(w * t + j);
    }
    const ControllerOutput& out = controller.update(t, q, v);
    ASSERT_EQ(out.status, qp::Status::Optimal) << "tick " << k;
    changes += (previous_rows >= 0 && out.active_rows != previous_rows) ? 1 : 0;
    previous_rows = out.active_rows;
    const qp::Result& reference = cold.solve(controller.last_problem());
    ASSERT_EQ(reference.status, qp::Status::Optimal);
    worst = std::max(worst,
                     (controller.last_result().x - reference.x).norm() / (1 + reference.x.norm()));
    warm_iterations += out.iterations;
    cold_iterations += reference.iterations;
  }
  EXPECT_LE(worst, 1e-8);
  EXPECT_GE(changes, 10);
  EXPECT_LT(warm_iterations, cold_iterations);
  std::cout << "warm vs cold: max relative difference " << worst << ", row-count changes "
            << changes << ", iterations warm " << warm_iterations << " cold " << cold_iterations
            << "\n";
}

TEST(TaskSpaceControllerAllocation, NoAllocationAfterTheFirstTickWithTheSameRowCount) {
#ifdef ODILAB_TEST_SANITIZED
  GTEST_SKIP() << "the malloc interposer is off under sanitizers";
#else
  plants::SimbodyRobotModel source(test::arm7_tree());
  test::ReplayModel model(source);
  // A smooth path away from the joint limits: the same rows are active on every tick.
  std::vector<Eigen::VectorXd> qs, vs;
  for (int k = 0; k < 20; ++k) {
    const double t = 0.005 * k;
    qs.emplace_back(Eigen::VectorXd::Constant(7, 0.2 * std::sin(t)));
    vs.emplace_back(Eigen::VectorXd::Constant(7, 0.2 * std::cos(t)));
    model.record(qs.back(), vs.back());
  }
  ControllerSettings settings;
  TaskSpaceController controller(model, settings);
  controller.add_task(std::make_unique<PostureTask>(model, Eigen::VectorXd::Zero(7), TaskGains{}));
  controller.add_task(std::make_unique<FramePositionTask>(
      model, "tool0", Eigen::Vector3d(0.2, 0.3, 0.6), TaskGains{10.0, 40.0, -1.0}));
  controller.add_task(std::make_unique<FrameOrientationTask>(
      model, "tool0", Eigen::Matrix3d::Identity(), TaskGains{}));
  controller.add_task(std::make_unique<ComTask>(model, Eigen::Vector3d(0, 0, 0.5), TaskGains{}));
  add_joint_rows(controller, model);
  controller.add_constraint(
      std::make_unique<test::FrameHeightRow>(model, "tool0", constant_bound(0.05)),
      formulation(FormulationKind::kVelocityDamper));
  controller.update(0.0, qs[0], vs[0]);
  const int rows = controller.output().active_rows;
  long worst = 0;
  for (std::size_t k = 1; k < qs.size(); ++k) {
    allocations = 0;
    counting = true;
    const ControllerOutput& out = controller.update(0.005 * static_cast<double>(k), qs[k], vs[k]);
    counting = false;
    ASSERT_EQ(out.status, qp::Status::Optimal);
    ASSERT_EQ(out.active_rows, rows);
    worst = std::max(worst, allocations.load());
  }
  EXPECT_EQ(worst, 0);
  EXPECT_GE(rows, 15);
#endif
}

TEST(TaskSpaceControllerTiming, ArmWithPostureFramePositionAndTwentyRows) {
  plants::SimbodyRobotModel model(test::arm7_tree());
  ControllerSettings settings;
  TaskSpaceController controller(model, settings);
  controller.add_task(std::make_unique<PostureTask>(model, Eigen::VectorXd::Zero(7), TaskGains{}));
  controller.add_task(std::make_unique<FramePositionTask>(
      model, "tool0", Eigen::Vector3d(0.2, 0.3, 0.6), TaskGains{10.0, 40.0, -1.0}));
  // 14 adaptive joint position rows (in the QP near the limits), 14 velocity rows and 6
  // always active CBF rows: 20 to 34 QP rows.
  add_joint_rows(controller, model);
  std::vector<JointRows::Row> cbf_rows;
  for (int j = 0; j < 3; ++j) {
    const core::JointInfo& joint = model.joints()[static_cast<std::size_t>(j)];
    cbf_rows.push_back({j, 1.0, constant_bound(joint.lower - 0.2)});
    cbf_rows.push_back({j, -1.0, constant_bound(-joint.upper - 0.2)});
  }
  controller.add_constraint(std::make_unique<JointRows>(model, cbf_rows),
                            formulation(FormulationKind::kExponentialCbf));
  std::vector<double> total, model_s, build_s, solve_s, rows;
  for (int k = 0; k < 1000; ++k) {
    const double t = 0.005 * k;
    Eigen::VectorXd q(7), v(7);
    for (int j = 0; j < 7; ++j) {
      const core::JointInfo& joint = model.joints()[static_cast<std::size_t>(j)];
      const double middle = 0.5 * (joint.upper + joint.lower);
      const double amplitude = 0.45 * (joint.upper - joint.lower);
      q(j) = middle + amplitude * std::sin(0.7 * t + j);
      v(j) = 0.7 * amplitude * std::cos(0.7 * t + j);
    }
    const auto start = std::chrono::steady_clock::now();
    const ControllerOutput& out = controller.update(t, q, v);
    total.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    ASSERT_EQ(out.status, qp::Status::Optimal);
    model_s.push_back(out.timing.model_s);
    build_s.push_back(out.timing.build_s);
    solve_s.push_back(out.timing.solve_s);
    rows.push_back(out.active_rows);
    EXPECT_GE(out.timing.model_s, 0.0);
    EXPECT_LE(out.timing.model_s + out.timing.build_s + out.timing.solve_s, total.back());
  }
  auto median = [](std::vector<double> x) {
    std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
    return x[x.size() / 2];
  };
  std::cout << "arm7 tick (1000 ticks, median): total " << median(total) * 1e6 << " us, model "
            << median(model_s) * 1e6 << " us, build " << median(build_s) * 1e6 << " us, solve "
            << median(solve_s) * 1e6 << " us; active rows median " << median(rows) << " (min "
            << *std::min_element(rows.begin(), rows.end()) << ", max "
            << *std::max_element(rows.begin(), rows.end()) << ")\n";
  RecordProperty("median_tick_us", test::scientific(median(total) * 1e6));
}

TEST(TaskSpaceControllerValidation, SettingsContactsAndStatesAreChecked) {
  plants::SimbodyRobotModel arm(test::arm7_tree()), humanoid(test::jvrc1_tree());
  auto with = [&](auto change) {
    ControllerSettings s;
    change(s);
    return parameter_of([&] { TaskSpaceController(arm, s); });
  };
  EXPECT_EQ(with([](ControllerSettings& s) { s.dt_s = 0; }), "dt");
  EXPECT_EQ(with([](ControllerSettings& s) { s.regularization = 0; }), "regularization");
  EXPECT_EQ(with([](ControllerSettings& s) { s.fallback_decay = 1.5; }), "fallback_decay");
  EXPECT_EQ(with([](ControllerSettings& s) { s.max_dumps = -1; }), "max_dumps");
  EXPECT_EQ(with([](ControllerSettings&) {}), "none");

  TaskSpaceController fixed(arm, ControllerSettings{});
  EXPECT_EQ(parameter_of([&] { fixed.add_contact(foot("tool0")); }), "contact");
  EXPECT_EQ(
      parameter_of([&] { fixed.update(0.0, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(7)); }),
      "q");
  Eigen::VectorXd nan_v = Eigen::VectorXd::Zero(7);
  nan_v(3) = std::nan("");
  EXPECT_EQ(parameter_of([&] { fixed.update(0.0, Eigen::VectorXd::Zero(7), nan_v); }), "v");
  EXPECT_EQ(parameter_of([&] { fixed.rows(0); }), "constraint");

  TaskSpaceController floating(humanoid, ControllerSettings{});
  Contact bad = foot("R_ANKLE_P_S");
  bad.friction = 0;
  EXPECT_EQ(parameter_of([&] { floating.add_contact(bad); }), "friction");
  bad = foot("R_ANKLE_P_S");
  bad.generators = 2;
  EXPECT_EQ(parameter_of([&] { floating.add_contact(bad); }), "generators");
  bad = foot("no_such_frame");
  EXPECT_EQ(parameter_of([&] { floating.add_contact(bad); }), "frame");
  bad = foot("R_ANKLE_P_S");
  bad.points.clear();
  EXPECT_EQ(parameter_of([&] { floating.add_contact(bad); }), "points");
  bad = foot("R_ANKLE_P_S");
  bad.normal.setZero();
  EXPECT_EQ(parameter_of([&] { floating.add_contact(bad); }), "normal");
  EXPECT_EQ(floating.num_variables(), humanoid.nv() + static_cast<int>(humanoid.joints().size()));
}

}  // namespace
}  // namespace odilab::controller
