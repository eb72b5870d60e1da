#include "odilab/controller/task_space_controller.hpp"

#include "constraint_rows.hpp"
#include "contact_set.hpp"
#include "fallback.hpp"
#include "odilab/controller/qp/farkas.hpp"
#include "odilab/controller/qp/solver.hpp"
#include "odilab/core/error.hpp"
#include "task_cost.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

namespace odilab::controller {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start, Clock::time_point end) {
  return std::chrono::duration<double>(end - start).count();
}

void validate(const ControllerSettings& settings) {
  core::require_positive("dt", settings.dt_s);
  core::require_positive("regularization", settings.regularization);
  core::require_in_range("fallback_decay", settings.fallback_decay, 0.0, 1.0);
  if (settings.max_dumps < 0) {
    throw core::InvalidInput("max_dumps", std::to_string(settings.max_dumps), ">= 0");
  }
}

void require_state(std::string_view name, const Eigen::VectorXd& x, int size) {
  if (x.size() != size) {
    throw core::InvalidInput(std::string(name), std::to_string(x.size()) + " entries",
                             std::to_string(size) + " entries");
  }
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    core::require_finite(name, x(i));
  }
}

}  // namespace

struct TaskSpaceController::Impl {
  core::RobotModel* model;
  ControllerSettings settings;
  qp::Solver solver;

  std::vector<std::unique_ptr<Task>> tasks;
  detail::ConstraintRows rows;
  detail::ContactSet contacts;

  // Layout of chi = (vdot, tau, beta): sizes are fixed by the tasks, constraints and contacts
  // added; `layout_ready` is false after an add() until the next update() resizes the buffers.
  int nv = 0, nj = 0, nb = 0;
  bool layout_ready = false;
  std::vector<int> joint_v, joint_q;
  Eigen::VectorXd tau_min, tau_max;

  // Per-tick buffers.
  std::vector<TaskEvaluation> task_evaluations;
  std::vector<double> task_errors;
  Eigen::VectorXd residual;  // largest task dimension
  Eigen::MatrixXd M;
  Eigen::VectorXd N, work;
  qp::Problem problem;
  qp::ActiveSet warm;
  bool warm_valid = false;
  int reserved_n = -1, reserved_eq = -1, reserved_rows = -1;

  Eigen::VectorXd previous_vdot;
  ControllerOutput output;
  long tick = 0;
  int dumps = 0;

  Impl(core::RobotModel& m, const ControllerSettings& s)
      : model(&m), settings(s), solver(s.qp), nv(m.nv()), nj(static_cast<int>(m.joints().size())) {
    for (const core::JointInfo& joint : m.joints()) {
      joint_v.push_back(joint.v_index);
      joint_q.push_back(joint.q_index);
    }
    tau_min.setConstant(nj, -kInf);
    tau_max.setConstant(nj, kInf);
    if (settings.torque_limits) {
      for (int j = 0; j < nj; ++j) {
        const double limit = m.joints()[static_cast<std::size_t>(j)].effort_limit;
        if (std::isfinite(limit) && limit > 0) {
          tau_min(j) = -limit;  // eq. 3
          tau_max(j) = limit;
        }
      }
    }
    previous_vdot.setZero(nv);
  }

  int num_variables() const { return nv + nj + contacts.generators(); }
  int num_equalities() const { return nv + 6 * contacts.frames(); }

  /// Sizes every buffer for the current tasks, constraints and contacts.
  void prepare_layout() {
    nb = contacts.generators();
    const int n = num_variables();
    task_evaluations.resize(tasks.size());
    task_errors.assign(tasks.size(), 0.0);
    int largest = 0;
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      task_evaluations[i].resize(tasks[i]->dimension(), nv);
      largest = std::max(largest, tasks[i]->dimension());
    }
    residual.setZero(largest);
    rows.resize(nv);
    contacts.resize(nv);
    M.setZero(nv, nv);
    N.setZero(nv);
    work.setZero(nv);
    problem = qp::Problem::zeros(n, num_equalities(), 0);
    // Bounds (eq. 3 on tau, beta >= 0): constant for the layout.
    problem.lb.segment(nv, nj) = tau_min;
    problem.ub.segment(nv, nj) = tau_max;
    problem.lb.tail(nb).setZero();
    // The -S' block of the equation of motion (eq. 1) is constant: S' tau puts tau_j on row v_j.
    for (int j = 0; j < nj; ++j) {
      problem.A_eq(joint_v[static_cast<std::size_t>(j)], nv + j) = -1.0;
    }
    warm.rows.reserve(static_cast<std::size_t>(rows.total_rows()));
    warm.bounds.assign(static_cast<std::size_t>(n), qp::Side::Inactive);
    warm_valid = false;
    output.vdot.setZero(nv);
    output.tau.setZero(nj);
    output.beta.setZero(nb);
    output.contact_forces.setZero(3 * Eigen::Index{contacts.points()});
    output.command.setZero(nj);
    output.v_star.setZero(nj);
    output.dump_path.reserve(256);
    layout_ready = true;
  }

  /// Model quantities, tasks, contacts and constraint rows at (q, v) and t.
  void evaluate_model(double t_s, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    model->set_state(q, v);
    model->mass_matrix(M);
    model->bias_forces(N);
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      tasks[i]->evaluate(*model, task_evaluations[i]);
      task_errors[i] = task_evaluations[i].error.norm();
    }
    contacts.evaluate(*model);
    rows.evaluate(*model, t_s);
  }

  /// The QP of eq. 14 for this tick (formulations run here).
  void build(double t_s) {
    const int n_rows = rows.update_formulations(t_s);
    const int n = num_variables();
    problem.H.setZero();
    problem.g.setZero();
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      detail::add_task_cost(*tasks[i], task_evaluations[i], residual.head(tasks[i]->dimension()),
                            problem);
    }
    detail::complete_symmetric_cost(problem);
    problem.H.diagonal().array() += 2.0 * settings.regularization;  // eps |chi|^2 (eq. 14)
    // eq. 1: M vdot - S' tau - sum_p J_p' G_p beta_p = -N (all nv rows, the base's included).
    problem.A_eq.topLeftCorner(nv, nv) = M;
    problem.A_eq.topRightCorner(nv, nb) = -contacts.force_map();
    problem.b_eq.head(nv) = -N;
    // Contacts: J_c vdot = -(Jdot_c v + gamma J_c v) (Xdd + gamma Xd = 0).
    const int nc_rows = 6 * contacts.frames();
    problem.A_eq.bottomLeftCorner(nc_rows, nv) = contacts.jacobians();
    problem.b_eq.tail(nc_rows) = contacts.rhs();
    // Active constraint rows (eq. 10), l = lower side, u = +inf.
    if (problem.C.rows() != n_rows) {
      problem.C.resize(n_rows, n);  // allocates when the number of active rows changes
      problem.l.resize(n_rows);
      problem.u.resize(n_rows);
    }
    rows.fill(problem);
    // Warm start: each row's side in the previous QP, mapped by row identity.
    const qp::Result& previous = solver.result();
    if (warm_valid) {
      rows.map_warm_start(previous.active, warm.rows);
      for (std::size_t i = 0; i < warm.bounds.size(); ++i) {
        warm.bounds[i] = previous.active.bounds[i];
      }
    } else {
      warm.rows.assign(static_cast<std::size_t>(n_rows), qp::Side::Inactive);
      std::fill(warm.bounds.begin(), warm.bounds.end(), qp::Side::Inactive);
    }
    if (n > reserved_n || problem.num_equalities() > reserved_eq || n_rows > reserved_rows) {
      reserved_n = std::max(reserved_n, n);
      reserved_eq = std::max(reserved_eq, problem.num_equalities());
      reserved_rows = std::max(reserved_rows, n_rows);
      solver.reserve(n, problem.num_equalities(), n_rows);
    }
  }

  /// output.conflict from the infeasible QP's Farkas certificate (allocates: failed ticks only).
  void name_conflict() {
    const std::optional<qp::FarkasCertificate> certificate = qp::farkas_certificate(problem);
    if (!certificate) {
      return;
    }
    std::vector<char> named(rows.constraints().size(), 0);
    for (int k = 0; k < problem.num_rows(); ++k) {
      if (certificate->row_in_conflict(k)) {
        named[static_cast<std::size_t>(rows.constraint_of_qp_row(k))] = 1;
      }
    }
    for (std::size_t c = 0; c < named.size(); ++c) {
      if (named[c] != 0) {
        output.conflict.push_back(rows.constraints()[c]->name());
      }
    }
    bool torque = false;
    bool friction = false;
    for (int j = nv; j < num_variables(); ++j) {
      if (certificate->bound_in_conflict(j)) {
        (j < nv + nj ? torque : friction) = true;
      }
    }
    if (torque) {
      output.conflict.emplace_back("torque_limits");
    }
    if (friction) {
      output.conflict.emplace_back("friction_cones");
    }
  }

  /// Fills the output from a solved QP or from the fallback.
  void take_solution(const qp::Result& result) {
    output.status = result.status;
    output.iterations = result.iterations;
    output.active_rows = rows.active_rows();
    output.fallback = result.status != qp::Status::Optimal;
    output.dump_path.clear();
    output.conflict.clear();
    if (!output.fallback) {
      output.vdot = result.x.head(nv);
      output.tau = result.x.segment(nv, nj);
      output.beta = result.x.tail(nb);
      contacts.point_forces(output.beta, output.contact_forces);
      return;
    }
    // Fallback: vdot = decay * previous vdot, tau from eq. 1 clipped to eq. 3, no contact force
    // coefficients; the failed QP is dumped.
    output.vdot = settings.fallback_decay * previous_vdot;
    detail::fallback_torque(M, N, output.vdot, model->floating_base(), joint_v,
                            contacts.jacobians(), tau_min, tau_max, work, output.tau);
    output.beta.setZero();
    output.contact_forces.setZero();
    if (result.status == qp::Status::Infeasible) {
      name_conflict();
    }
    if (!settings.dump_folder.empty() && dumps < settings.max_dumps) {
      output.dump_path = detail::write_dump(settings.dump_folder, tick, problem);
      ++dumps;
    }
  }

  /// Torque or position command from vdot: q* = q + dt v + dt^2/2 vdot, v* = v + dt vdot per
  /// joint, from the measured state.
  void command(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
    const double dt = settings.dt_s;
    for (int j = 0; j < nj; ++j) {
      const int iv = joint_v[static_cast<std::size_t>(j)];
      const int iq = joint_q[static_cast<std::size_t>(j)];
      output.v_star(j) = v(iv) + dt * output.vdot(iv);
      const double q_star = q(iq) + dt * v(iv) + 0.5 * dt * dt * output.vdot(iv);
      output.command(j) = settings.output == OutputMode::kPosition ? q_star : output.tau(j);
    }
  }
};

TaskSpaceController::TaskSpaceController(core::RobotModel& model,
                                         const ControllerSettings& settings) {
  validate(settings);
  impl_ = std::make_unique<Impl>(model, settings);
}

TaskSpaceController::~TaskSpaceController() = default;
TaskSpaceController::TaskSpaceController(TaskSpaceController&&) noexcept = default;
TaskSpaceController& TaskSpaceController::operator=(TaskSpaceController&&) noexcept = default;

Task& TaskSpaceController::add_task(std::unique_ptr<Task> task) {
  if (task == nullptr) {
    throw core::InvalidInput("task", "null", "a task");
  }
  impl_->tasks.push_back(std::move(task));
  impl_->layout_ready = false;
  return *impl_->tasks.back();
}

Constraint& TaskSpaceController::add_constraint(
    std::unique_ptr<Constraint> constraint, const analysis::FormulationParameters& formulation) {
  Constraint& added = impl_->rows.add(std::move(constraint), formulation);
  impl_->layout_ready = false;
  return added;
}

void TaskSpaceController::set_constraint_enabled(int c, bool enabled) {
  impl_->rows.set_enabled(c, enabled);
}

bool TaskSpaceController::constraint_enabled(int c) const {
  return impl_->rows.enabled(c);
}

void TaskSpaceController::add_contact(const Contact& contact) {
  impl_->contacts.add(*impl_->model, contact);
  impl_->layout_ready = false;
}

void TaskSpaceController::reset() {
  impl_->rows.reset();
  impl_->previous_vdot.setZero();
  impl_->warm_valid = false;
  impl_->tick = 0;
  impl_->dumps = 0;
}

const ControllerOutput& TaskSpaceController::update(double t_s, const Eigen::VectorXd& q,
                                                    const Eigen::VectorXd& v) {
  Impl& s = *impl_;
  core::require_finite("t", t_s);
  require_state("q", q, s.model->nq());
  require_state("v", v, s.model->nv());
  if (!s.layout_ready) {
    s.prepare_layout();
  }
  const Clock::time_point start = Clock::now();
  s.evaluate_model(t_s, q, v);
  const Clock::time_point evaluated = Clock::now();
  s.build(t_s);
  const Clock::time_point built = Clock::now();
  const qp::Result& result = s.solver.solve(s.problem, s.warm);
  const Clock::time_point solved = Clock::now();
  s.take_solution(result);
  s.command(q, v);
  s.output.timing = {seconds_since(start, evaluated), seconds_since(evaluated, built),
                     seconds_since(built, solved)};
  s.rows.commit();
  s.warm_valid = result.status == qp::Status::Optimal;
  s.previous_vdot = s.output.vdot;
  ++s.tick;
  return s.output;
}

const ControllerOutput& TaskSpaceController::output() const noexcept {
  return impl_->output;
}

const qp::Problem& TaskSpaceController::last_problem() const noexcept {
  return impl_->problem;
}

const qp::Result& TaskSpaceController::last_result() const noexcept {
  return impl_->solver.result();
}

const std::vector<std::unique_ptr<Task>>& TaskSpaceController::tasks() const noexcept {
  return impl_->tasks;
}

const std::vector<std::unique_ptr<Constraint>>& TaskSpaceController::constraints() const noexcept {
  return impl_->rows.constraints();
}

std::span<const RowRecord> TaskSpaceController::rows(int c) const {
  return impl_->rows.records(c);
}

double TaskSpaceController::task_error(int i) const {
  if (i < 0 || i >= static_cast<int>(impl_->task_errors.size())) {
    throw core::InvalidInput("task", std::to_string(i),
                             "an index below " + std::to_string(impl_->task_errors.size()));
  }
  return impl_->task_errors[static_cast<std::size_t>(i)];
}

int TaskSpaceController::num_variables() const noexcept {
  return impl_->num_variables();
}

const ControllerSettings& TaskSpaceController::settings() const noexcept {
  return impl_->settings;
}

}  // namespace odilab::controller
