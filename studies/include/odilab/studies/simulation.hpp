#pragma once

/// @file
/// The closed loop of a robot: joint sensors -> task-space QP controller -> multibody plant,
/// under a zero-order hold at the control period dt (docs/studies.md, "Simulation").
///
/// Every tick k, t_k = k dt (from the integer k, never accumulated), step() does:
/// 1. truth:   the plant's state (q_k, v_k);
/// 2. sense:   (q_meas, v_meas) = JointSensor(q_k, v_k) (noise, quantisation, finite-difference
///             velocity, low-pass, delay); a floating base (if any) is passed through exactly,
///             or, with SimulationSettings::imu, estimated from the IMU and the leg kinematics
///             (controller/base_estimator.hpp) on the controller's model;
/// 3. control: TaskSpaceController::update(t_k, q_meas, v_meas) on the controller's model (a
///             SimbodyRobotModel of the same tree, or of plants::perturbed(tree) for a model
///             mismatch), giving tau* (torque servo) or q*, v* (position servo);
/// 4. record:  every constraint row evaluated again on a second model at the TRUE state (the
///             metrics are of the true margins, not of the measured ones), the commanded margin
///             acceleration of the active rows (for the chattering index), and the CSV row;
/// 5. hold and integrate: plants::MultibodyPlant::step() holds the command over [t_k, t_k+1]:
///             tau* (torque servo), or the reference q*, v* of PositionReference (position
///             servo).
/// Ticks k = 0 .. K-1 are controlled, K = round(t_end / dt); the final state at t_K enters the
/// margin metrics (finish()).
///
/// Metrics per row, per constraint and per group (MarginAccumulator of margin_metrics.hpp, the
/// same accumulator as the single-constraint loop's) of the TRUE margins, with u the commanded
/// acceleration of the margin (J_s vdot* + Jdot_s v - bound'' for position rows, - bound' for
/// velocity rows); a constraint disabled by an event is neither observed nor commanded while it
/// is disabled. QP: failures (status not Optimal, the controller's fallback is used), ticks per
/// status, iterations. Wall time: model, QP
/// build, QP solve (the controller's own split), integration, recording; real-time factor =
/// simulated time / wall time.
///
/// Not thread-safe; one instance per thread. After the first tick, step() allocates nothing of
/// its own (Simbody allocates inside some model queries, plants/simbody_robot_model.hpp).

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "odilab/controller/task_space_controller.hpp"
#include "odilab/core/cancellation.hpp"
#include "odilab/core/progress.hpp"
#include "odilab/plants/imu.hpp"
#include "odilab/plants/joint_sensor.hpp"
#include "odilab/plants/multibody_plant.hpp"
#include "odilab/plants/robot_description.hpp"
#include "odilab/plants/simbody_robot_model.hpp"
#include "odilab/studies/margin_metrics.hpp"

namespace odilab::studies {

/// What the position servo is sent (plant.servo.mode == kPosition).
enum class PositionReference {
  /// The reference integrates the QP's accelerations on itself, as position-controlled robots
  /// are driven (mc_rtc integrates its control robot): q*_k+1 = q*_k + dt v*_k + dt^2/2 vdot_k,
  /// v*_k+1 = v*_k + dt vdot_k from q*_0 = q0, v*_0 = v0; the QP still sees the measured state.
  /// The servo's static error (gravity / kp) then does not accumulate.
  kIntegrated,
  /// The controller's own q*, v* (TaskSpaceController: integrated from the MEASURED state each
  /// tick). A PD servo without gravity feed-forward then sags by gravity / kp every tick, which
  /// the tasks see as a drift: only usable with very stiff servos.
  kMeasured,
};

/// "integrated" or "measured".
std::string_view to_string(PositionReference reference);

/// Everything a Simulation needs besides the robot, its tasks and constraints.
struct SimulationSettings {
  double dt_s = 0.005;   ///< control period [s], finite, > 0 (overrides plant, sensor, controller)
  double t_end_s = 3.0;  ///< duration [s], > 0 (round(t_end / dt) ticks, at most 1e7)
  plants::PlantOptions plant;       ///< the plant (servo mode, gains, integrator, tolerances)
  plants::SensorParameters sensor;  ///< the joint encoders (noise in rad)
  /// The controller's model is built from perturbed(tree, *model_perturbation) when set.
  std::optional<plants::ModelPerturbation> model_perturbation;
  /// The controller; its dt_s and output mode are set from dt_s and plant.servo.mode.
  controller::ControllerSettings controller;
  PositionReference position_reference = PositionReference::kIntegrated;
  /// The IMU of the floating-base estimator (plants/imu.hpp). When set (a floating-base robot
  /// with feet in plant.contacts), the controller sees the base state of
  /// controller::KinematicInertialEstimator (its feet: plant.contacts.feet, assumed fixed where
  /// they are at reset; in contact: every foot, or on unilateral contacts the feet the plant
  /// reports in contact, as foot force sensors would tell) instead of the true base; every metric
  /// still uses the truth, and the estimation error is recorded per tick. Unset: the controller
  /// reads the true base.
  std::optional<plants::ImuParameters> imu;
};

/// How run() ended.
struct SimulationOutcome {
  long ticks = 0;       ///< ticks asked for
  long ticks_done = 0;  ///< ticks run (rows in the CSV)
  bool interrupted = false;
  bool integrator_failed = false;
  std::string message;            ///< the integrator's message when it failed
  std::filesystem::path csv;      ///< simulation.csv or simulation.partial.csv (empty: none)
  std::filesystem::path summary;  ///< summary.json (empty: none)
  double wall_time_s = 0;
};

/// Options of Simulation::run().
struct SimulationRunOptions {
  std::filesystem::path out_dir;  ///< empty: no files (metrics only)
  std::string parameter = "out";  ///< named by errors about out_dir
  /// Advanced once per tick (not finished: one bar may span several runs); nullptr: none.
  core::ProgressBar* progress = nullptr;
  const core::CancellationToken* cancel = nullptr;  ///< polled every tick
  long stop_after = 0;   ///< > 0: behave as interrupted after this many ticks (tests)
  nlohmann::json extra;  ///< merged into summary.json (object)
  /// Called on summary.json's content just before it is written (after finish()).
  std::function<void(nlohmann::json&)> amend_summary;
  /// Called before each tick with its time t_k (a scenario's events and scheduled targets).
  std::function<void(double t_s)> before_tick;
};

/// A robot in closed loop. Build it, add tasks and constraints through controller() and
/// add_constraint(), then reset() and step() (or run()).
class Simulation {
 public:
  /// Builds the plant, the controller's model, the truth model, the sensor and the controller.
  /// Throws core::InvalidInput naming the setting ("dt", "t_end", or the plant's, sensor's and
  /// controller's own parameter names).
  Simulation(const plants::KinematicTree& tree, const SimulationSettings& settings);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// The controller's model (to build tasks and constraints against).
  core::RobotModel& model() noexcept;
  /// The model evaluated at the true state (the state of the last step(), or the final state
  /// after finish()).
  const core::RobotModel& truth() const noexcept;
  controller::TaskSpaceController& controller() noexcept;
  const controller::TaskSpaceController& controller() const noexcept;
  const plants::MultibodyPlant& plant() const noexcept;
  const SimulationSettings& settings() const noexcept;

  /// Adds a task to the controller.
  controller::Task& add_task(std::unique_ptr<controller::Task> task, std::string unit);
  /// Adds a constraint to the controller; `unit` is the unit of its quantity s ("m", "rad"),
  /// used in the CSV column names (velocity rows: unit/s). Constraints with the same `group`
  /// (default: the constraint's name) are also aggregated together (group_metrics()), e.g.
  /// the collision constraints of several links with one obstacle.
  /// The formulation's control period is set to dt here (analysis::set_period()).
  controller::Constraint& add_constraint(std::unique_ptr<controller::Constraint> constraint,
                                         analysis::FormulationParameters formulation,
                                         std::string unit, std::string group = {});

  /// Restarts at t = 0 from (q0, v0) (plant, sensor, controller, metrics). Sizes the CSV
  /// columns and every buffer: add tasks and constraints before. Throws core::InvalidInput
  /// ("q0", "v0") on a wrong size or a non-finite entry.
  void reset(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0);
  /// One tick (see the file comment). Returns false, leaving the plant at t_k, if the plant's
  /// integrator failed (message() says why).
  bool step();
  /// Evaluates the final state t_K into the margin metrics (once, after the last step()).
  void finish();

  long tick() const noexcept;
  long ticks() const noexcept;  ///< K
  double time() const noexcept;
  const std::string& message() const noexcept;

  /// The unit of each constraint's quantity s ("m", "rad"), in insertion order.
  const std::vector<std::string>& constraint_units() const noexcept;
  /// The group index (into group_names()) of each constraint.
  const std::vector<std::size_t>& constraint_groups() const noexcept;
  /// The unit of each task's error.
  const std::vector<std::string>& task_units() const noexcept;
  /// The true margin of row r of constraint c at the last evaluation (position rows: s - bound;
  /// velocity rows: sdot - bound); std::out_of_range for a bad index.
  double true_margin(std::size_t c, std::size_t r) const;
  /// |e| of each task at the last tick, and its largest so far.
  const std::vector<double>& task_final_errors() const noexcept;
  const std::vector<double>& task_max_errors() const noexcept;
  /// What the QP did over the ticks done.
  struct QpStatistics {
    long failures = 0;                   ///< ticks whose status was not Optimal
    long fallback_ticks = 0;             ///< ticks that used the fallback
    std::array<long, 5> status_ticks{};  ///< per controller::qp::Status, in its order
    long max_iterations = 0;
    long total_iterations = 0;
    int max_active_rows = 0;
    /// Ticks per conflict of an infeasible QP (ControllerOutput::conflict, its names joined by
    /// '+'), in name order.
    std::map<std::string, long> conflicts;
  };
  const QpStatistics& qp_statistics() const noexcept;
  /// Error of the estimated base at one tick (all zero without an estimator,
  /// SimulationSettings::imu).
  struct BaseEstimationError {
    double position_m = 0;       ///< |p_est - p_true| of the base origin [m]
    double orientation_rad = 0;  ///< angle of R_true' R_est [rad]
    double velocity_mps = 0;     ///< |pdot_est - pdot_true| [m/s]
  };
  /// True when the controller sees the estimated base (SimulationSettings::imu set).
  bool estimates_base() const noexcept;
  /// The error of the last tick's estimate, and the largest of each entry so far.
  const BaseEstimationError& base_estimation_error() const noexcept;
  const BaseEstimationError& max_base_estimation_error() const noexcept;
  /// Wall time of the last tick's integration [s].
  double last_integration_s() const noexcept;
  /// The wrench [torque; force] [N m; N] of the ground on each foot (the order of
  /// contacts.feet), world frame, at the foot frame's origin, at the start of the last tick
  /// (its state, under the command held until then); empty without contacts. Not evaluated
  /// (left as they were) while run() writes no files.
  const std::vector<core::Vector6d>& contact_wrenches() const noexcept;
  /// Unilateral contacts: each foot's contact (normal force, centre of pressure, friction
  /// ratio, in contact) at the same instant; empty for the other contact models.
  const std::vector<plants::FootContact>& foot_contacts() const noexcept;

  /// Metrics so far: per constraint and per row of each constraint.
  const std::vector<MarginMetrics>& constraint_metrics() const noexcept;
  const std::vector<std::vector<MarginMetrics>>& row_metrics() const noexcept;
  /// Metrics of each group over the rows of all its constraints, and the group names, in
  /// order of first appearance.
  const std::vector<MarginMetrics>& group_metrics() const noexcept;
  const std::vector<std::string>& group_names() const noexcept;
  /// Index of a group by name; throws std::out_of_range when there is none.
  std::size_t group_index(std::string_view name) const;
  long qp_failures() const noexcept;
  /// Wall time [s] of every tick's controller (model + QP build + QP solve), tick order.
  const std::vector<double>& controller_times() const noexcept;
  /// Total wall time [s] of the parts: model, build, solve, integration, recording.
  struct WallTimes {
    double model_s = 0, build_s = 0, solve_s = 0, integration_s = 0, recording_s = 0;
    double total() const { return model_s + build_s + solve_s + integration_s + recording_s; }
  };
  const WallTimes& wall_times() const noexcept;
  /// Simulated seconds per wall second over the ticks done (0 before the first tick).
  double real_time_factor() const noexcept;

  /// reset() must have been called. Runs the remaining ticks, then finish(); writes through a
  /// SimulationRecorder (recorder.hpp) OUT/simulation.csv (or simulation.partial.csv when
  /// interrupted or failed) and OUT/summary.json when out_dir is set. Files are created only when
  /// the first tick is done; throws core::InvalidInput naming options.parameter if the folder
  /// cannot be created.
  SimulationOutcome run(const SimulationRunOptions& options);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The names of an infeasible QP's conflict (ControllerOutput::conflict) joined by '+', as
/// simulation.csv's `qp_conflict` and summary.json's `qp.conflicts` write them.
std::string conflict_text(const std::vector<std::string>& names);

}  // namespace odilab::studies
