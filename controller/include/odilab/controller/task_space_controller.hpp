#pragma once

/// @file
/// The paper's 200 Hz task-space QP controller (eq. 14). Each tick, from the measured (q, v):
///
///   chi = (vdot, tau)           fixed base
///   chi = (vdot, tau, beta)     floating base with contacts, beta >= 0 the coefficients of the
///                               linearised friction-cone generators at each contact point
///                               (eq. 2)
///
///   minimise    sum_tasks w |J vdot + Jdot v - xdd*|^2 + eps |chi|^2               (eq. 14)
///   subject to  M vdot + N = S' tau + sum_points J_p' G_p beta_p                  (eq. 1)
///               J_c vdot + Jdot_c v + gamma_c J_c v = 0 per contact frame  (Xdd + gamma Xd = 0)
///               tau_min <= tau <= tau_max                                         (eq. 3)
///               beta >= 0
///               J_s vdot >= hdd_min + bound'' - Jdot_s v  for every active row      (eq. 10)
///
/// Rows of a constraint take their formulation from the analysis::FormulationParameters given
/// with it; each
/// row keeps its own activation state (an ODI row is in the QP only while h <= h_d, with the
/// gains frozen at activation). A QP that is not solved (infeasible, iteration limit, numerical
/// failure) is an event of the tick, not an exception: the tick uses the fallback
/// vdot = fallback_decay * (previous vdot) with tau from inverse dynamics clipped to the torque
/// bounds, and (if dump_folder is set) writes that QP in the `odilab qp` text format.

#include "odilab/analysis/formulation.hpp"
#include "odilab/controller/constraint.hpp"
#include "odilab/controller/qp/result.hpp"
#include "odilab/controller/qp/settings.hpp"
#include "odilab/controller/task.hpp"
#include "odilab/core/robot_model.hpp"

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace odilab::controller {

/// What the controller sends to the plant.
enum class OutputMode {
  kTorque,    ///< command = tau*
  kPosition,  ///< command = q* (with v*), vdot* double-integrated from the measured state
};

/// A surface contact of a floating-base robot: points fixed on a frame (e.g. the four corners
/// of a sole), each with a linearised friction cone of `generators` edges around the world
/// normal.
struct Contact {
  std::string frame;                    ///< frame the points are fixed on
  std::vector<Eigen::Vector3d> points;  ///< in the frame [m], >= 1
  Eigen::Vector3d normal{0, 0, 1};      ///< contact normal, world frame (unit after normalising)
  double friction = 0.7;                ///< Coulomb coefficient mu, finite, > 0
  int generators = 4;                   ///< edges of the pyramid, >= 3
  double gamma = 10.0;                  ///< Xdd + gamma Xd = 0 [1/s], finite, >= 0
};

/// Controller options.
struct ControllerSettings {
  double dt_s = 0.005;  ///< control period [s], finite, > 0
  OutputMode output = OutputMode::kTorque;
  double regularization = 1e-6;       ///< eps of eq. 14 on every entry of chi, finite, > 0
  bool torque_limits = true;          ///< bound tau by the joints' effort limits (when finite)
  double fallback_decay = 0.5;        ///< [-], in [0, 1]: fallback vdot = decay * previous vdot
  qp::Settings qp;                    ///< dense QP solver settings
  std::filesystem::path dump_folder;  ///< empty: failed QPs are not written
  int max_dumps = 10;                 ///< at most this many QP files per run, >= 0
};

/// One constraint row as the controller saw it this tick (for recording).
struct RowRecord {
  double h = 0;         ///< margin s - bound (position rows) [m, rad]
  double hd = 0;        ///< margin rate sdot - bound' (position rows); sdot - bound (velocity)
  double bound = 0;     ///< bound value
  bool active = false;  ///< in the QP this tick
  bool activated = false;
  double kp = 0, kv = 0;  ///< gains of the row bound (analysis::RowBound)
  double hdd_min = 0;     ///< row lower bound on the margin's acceleration (-inf inactive)
};

/// Wall time of one tick's parts [s].
struct TickTiming {
  double model_s = 0;  ///< set_state, M, N, task and constraint evaluations
  double build_s = 0;  ///< formulations, QP assembly
  double solve_s = 0;  ///< qp::Solver::solve
};

/// The outcome of one tick.
struct ControllerOutput {
  qp::Status status = qp::Status::InvalidInput;  ///< of the QP
  bool fallback = false;  ///< the QP failed and the fallback acceleration was used
  int iterations = 0;     ///< QP active-set changes
  int active_rows = 0;    ///< constraint rows in the QP
  Eigen::VectorXd vdot;   ///< nv
  Eigen::VectorXd tau;    ///< one per joint
  Eigen::VectorXd beta;   ///< friction-cone coefficients (empty for a fixed base)
  /// Force at each contact point, f_p = G_p beta_p (eq. 2), world frame [N], 3 per point in
  /// the order the contacts and their points were added (empty for a fixed base).
  Eigen::VectorXd contact_forces;
  Eigen::VectorXd command;  ///< tau (torque mode) or q* (position mode), one per joint
  Eigen::VectorXd v_star;   ///< position mode: v* per joint
  TickTiming timing;
  std::string dump_path;  ///< the QP file written this tick, if any
  /// An infeasible QP's conflicting constraints, from its Farkas certificate
  /// (qp::farkas_certificate): the names of the constraints whose rows take part, in insertion
  /// order, then "torque_limits" when a torque bound (eq. 3) does and "friction_cones" when a
  /// beta >= 0 bound does. The equation of motion and the contact equalities take part in
  /// almost every conflict and are not named. Empty when the QP was solved, failed otherwise,
  /// or no certificate was found.
  std::vector<std::string> conflict;
};

class TaskSpaceController {
 public:
  /// The model is used (not owned) every tick; it must outlive the controller. Throws
  /// core::InvalidInput naming the setting ("dt", "regularization", "fallback_decay",
  /// "max_dumps") when out of range.
  TaskSpaceController(core::RobotModel& model, const ControllerSettings& settings);
  ~TaskSpaceController();
  TaskSpaceController(const TaskSpaceController&) = delete;
  TaskSpaceController& operator=(const TaskSpaceController&) = delete;
  TaskSpaceController(TaskSpaceController&&) noexcept;
  TaskSpaceController& operator=(TaskSpaceController&&) noexcept;

  /// Adds a task; returns a reference valid for the controller's lifetime.
  Task& add_task(std::unique_ptr<Task> task);
  /// Adds a constraint whose rows use `formulation` (validated; InvalidInput "formulation"
  /// when its kind does not fit the constraint's RowKind).
  Constraint& add_constraint(std::unique_ptr<Constraint> constraint,
                             const analysis::FormulationParameters& formulation);
  /// Takes constraint c (insertion order) out of the QP or puts it back (timed events of a
  /// scenario). A disabled constraint is not evaluated, its rows are inactive and their
  /// formulations forget their activation, so that enabling it again activates them afresh.
  /// Throws core::InvalidInput("constraint") for a bad index.
  void set_constraint_enabled(int c, bool enabled);
  bool constraint_enabled(int c) const;
  /// Adds a contact (floating base only; InvalidInput "contact" otherwise).
  void add_contact(const Contact& contact);

  /// Forgets every row's activation and the previous tick (before a new run).
  void reset();

  /// One tick at time t from the measured state (sizes model.nq(), model.nv()). Throws
  /// core::InvalidInput ("q", "v") for a wrong size or a non-finite entry; every QP outcome is
  /// reported in the output.
  const ControllerOutput& update(double t_s, const Eigen::VectorXd& q, const Eigen::VectorXd& v);

  const ControllerOutput& output() const noexcept;
  /// The QP of the last tick (for tests and dumps).
  const qp::Problem& last_problem() const noexcept;
  const qp::Result& last_result() const noexcept;

  /// Tasks and constraints in insertion order.
  const std::vector<std::unique_ptr<Task>>& tasks() const noexcept;
  const std::vector<std::unique_ptr<Constraint>>& constraints() const noexcept;
  /// Row records of constraint c (size constraints()[c]->size()), at the last tick.
  std::span<const RowRecord> rows(int c) const;
  /// |e| of task i at the last tick.
  double task_error(int i) const;
  /// Number of decision variables (nv + joints + generators).
  int num_variables() const noexcept;
  const ControllerSettings& settings() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace odilab::controller
