#pragma once

/// @file
/// A robot from URDF as a continuous-time plant: Simbody's multibody dynamics plus an actuator
/// layer, stepped tick by tick under a zero-order-hold command.
///
/// Tick k covers [t_k, t_{k+1}] with t_k = t_0 + k dt (computed from the integer k, never by
/// accumulating dt). step() holds the command over the tick and integrates to exactly t_{k+1}.
/// Where the right-hand side jumps at t_k (a torque command, a held position reference), the
/// integrator restarts at t_k; with the cubic position reference, which is continuous in value
/// and rate across ticks, a SUNDIALS integrator continues instead (keeping its order and step
/// size), except on the first tick after reset() or a failure. With a floating base or welded
/// feet the state is then projected onto the constraints (unit base quaternion, feet on their
/// welds, mimic followers on their leaders) with Simbody's System::project(), and the integrator
/// restarts every tick. q and v (and every size below) are core::RobotModel's: the independent
/// coordinates, mimic followers excluded.
///
/// Equations of motion (Simbody, RobotModel's conventions for q, v, gravity):
///   M(q) vdot + N(q, v) = S' (tau_act + tau_passive) + sum_i J_i' f_i,
/// with, per joint j (of the n = joints().size() moving joints, in coordinate order):
/// * torque servo:   tau_act_j = sat_j(tau_cmd_j),
/// * position servo: tau_act_j = sat_j(kp_j (q*_j(t) - q_j) + kd_j (v*_j(t) - v_j)) (v*_j = 0
///   when velocity tracking is off), evaluated in continuous time, as a servo whose inner loop
///   runs much faster than the control rate (a position-controlled humanoid's joint servo); the
///   reference q*(t), v*(t) inside the tick follows ServoParameters::interpolation (held, or the
///   cubic Hermite curve of servo_reference.hpp from the previous tick's (q*, v*) to this one's),
/// * sat_j(x) = min(max(x, -e_j), e_j), e_j the effort limit (ServoParameters::effort_limit),
/// * tau_passive_j = -b_j v_j - c_j tanh(v_j / v_s): viscous damping b_j and Coulomb friction c_j
///   from the URDF <dynamics> tag, the friction smoothed with the regularisation velocity v_s
///   (PlantOptions::friction_velocity) so that the right-hand side stays Lipschitz,
/// * f_i the contact wrenches of the feet (ContactModel).
///
/// Integrators: core's SUNDIALS wrapper (CVODE Adams, CVODE BDF, ARKODE explicit RK, ARKODE DIRK)
/// with tolerances rtol, atol on the state [q; v]; Simbody's own Runge-Kutta-Merson integrator as
/// the reference for tests and benchmarks (accuracy rtol; it projects on the constraints each
/// step).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "odilab/core/robot_model.hpp"
#include "odilab/plants/robot_description.hpp"
#include "odilab/plants/unilateral_contact.hpp"

namespace odilab::plants {

/// What the command of step() means.
enum class ServoMode {
  kTorque,    ///< the command is the joint effort tau [N m or N], saturated at the effort limit
  kPosition,  ///< the command is q* (and optionally v*), tracked by a stiff PD servo
};

/// How the position servo's reference moves inside a tick [t_k, t_{k+1}].
enum class ReferenceInterpolation {
  /// q*, v* of step() held over the whole tick (a zero-order hold): the reference, and the
  /// servo torque with it, jumps at every tick.
  kHold,
  /// The cubic Hermite curve from the previous tick's (q*, v*) at t_k to step()'s (q*, v*) at
  /// t_{k+1} (servo_reference.hpp), and v*(t) its rate: continuous q* and v* across ticks, as
  /// a servo that interpolates its set-points. For a reference double-integrated from a held
  /// acceleration a (q*_k+1 = q*_k + dt v*_k + dt^2/2 a, v*_k+1 = v*_k + dt a) it is exactly
  /// q*_k + v*_k s + a s^2 / 2, the continuous-time meaning of that integration. On the first
  /// tick after reset() the reference is step()'s (q*, v*), held.
  kCubic,
};

/// "hold" or "cubic".
std::string_view to_string(ReferenceInterpolation interpolation);
/// Parses the names of to_string(); throws core::InvalidInput naming `parameter` otherwise.
ReferenceInterpolation parse_reference_interpolation(
    std::string_view text, const std::string& parameter = "servo_interpolation");

/// Integration method of the plant.
enum class PlantIntegrator {
  kCvodeAdams,               ///< CVODE Adams-Moulton, fixed-point iteration (non-stiff)
  kCvodeBdf,                 ///< CVODE BDF, Newton with a dense direct solver (stiff)
  kArkodeErk,                ///< ARKODE ERKStep, explicit adaptive Runge-Kutta (one-step)
  kArkodeDirk,               ///< ARKODE ARKStep, implicit SDIRK, Newton, dense (stiff, one-step)
  kSimbodyRungeKuttaMerson,  ///< Simbody's Runge-Kutta-Merson: the reference, for tests only
};

/// "cvode-adams", "cvode-bdf", "arkode-erk", "arkode-dirk" or "simbody-rkm".
std::string_view to_string(PlantIntegrator integrator);
/// Parses the names of to_string(); throws core::InvalidInput naming `parameter` otherwise.
PlantIntegrator parse_plant_integrator(std::string_view text,
                                       const std::string& parameter = "integrator");

/// The actuator layer. Each vector has one entry (used for every joint) or one per joint.
struct ServoParameters {
  ServoMode mode = ServoMode::kTorque;
  /// Position gains [N m/rad or N/m], finite, >= 0 (position mode only).
  Eigen::VectorXd kp = Eigen::VectorXd::Constant(1, 1000.0);
  /// Velocity gains [N m s/rad or N s/m], finite, >= 0 (position mode only).
  Eigen::VectorXd kd = Eigen::VectorXd::Constant(1, 50.0);
  /// Saturation of the actuator effort [N m or N], >= 0 (0: a passive joint), +inf for none;
  /// empty: the URDF effort limits (+inf where the file gives none). Applies in both modes.
  Eigen::VectorXd effort_limit;
  /// Position mode: track the v* of step(q*, v*) (true) or damp towards v* = 0 (false).
  bool track_velocity = true;
  /// Position mode: the reference inside a tick. kCubic by default: it is the exact
  /// continuous-time reference of a double-integrated acceleration, and spares the integrator
  /// a restart per tick (docs/plants.md, "Servo reference").
  ReferenceInterpolation interpolation = ReferenceInterpolation::kCubic;
};

/// How the feet touch the ground.
enum class ContactModel {
  kNone,        ///< no contact
  kWeld,        ///< each foot frame welded to the ground where it is at reset (Constraint::Weld):
                ///< the contacts as equality constraints
  kCompliant,   ///< each foot frame held where it is at reset by a stiff 6-D spring-damper (a
                ///< stand-in for the un-modelled ankle flexibility)
  kUnilateral,  ///< a sphere under each corner of each sole against a ground half-space
                ///< (Simbody's smooth Hunt-Crossley contact with friction, unilateral_contact.hpp)
};

/// "none", "weld", "compliant" or "unilateral".
std::string_view to_string(ContactModel model);
/// Parses the names of to_string(); throws core::InvalidInput naming `parameter` otherwise.
ContactModel parse_contact_model(std::string_view text, const std::string& parameter = "contacts");

/// Feet contacts. The compliant foot's wrench on the foot, at the foot frame origin F, world
/// frame: f = -k (p_F - p_A) - d pdot_F, torque = -k_r theta a - d_r omega_F, with (p_A, R_A)
/// the anchor pose (the foot's pose at reset) and theta a the rotation vector of R_F R_A'. Its
/// potential energy is k |p_F - p_A|^2 / 2 + k_r theta^2 / 2. The default gains are orders of
/// magnitude for a 50-100 kg humanoid, not identified values.
struct ContactParameters {
  ContactModel model = ContactModel::kNone;
  /// Foot frames (names of URDF links), e.g. {"R_ANKLE_P_S", "L_ANKLE_P_S"} for JVRC-1.
  std::vector<std::string> feet;
  double stiffness_n_per_m = 1e6;                ///< k, compliant model, finite, > 0
  double damping_ns_per_m = 3e3;                 ///< d, compliant model, finite, >= 0
  double rotational_stiffness_nm_per_rad = 1e4;  ///< k_r, compliant model, finite, > 0
  double rotational_damping_nms_per_rad = 1e2;   ///< d_r, compliant model, finite, >= 0
  /// The unilateral model's soles, ground and contact law (its `soles` one per foot).
  UnilateralContactParameters unilateral;
};

/// Ankle flexibility (docs/plants.md, "Ankle flexibility"): each foot of ContactParameters::feet is
/// split at its foot frame F into the ankle link and a sole body S that carries the contact (the
/// weld, the compliant spring or the unilateral corners), joined by a rotational bushing: a
/// Simbody Gimbal mobilizer (body-fixed X-Y-Z angles a, from F to S) with, per angle,
/// tau_i = -k a_i - d a_i' (MobilityLinearSpring and MobilityLinearDamper; potential energy
/// k |a|^2 / 2). The sole takes `sole_mass_kg` of the ankle link's mass, at the link's centre of
/// mass with the central inertia m_s r^2 about every axis (r = sole_gyration_radius_m); the ankle
/// link keeps the rest (same centre of mass, central inertia less m_s r^2), so that at zero
/// deflection the robot's mass distribution is the URDF's exactly. The
/// plant's q, v (and the controller's model) are the URDF's: the bushing's angles appear only in
/// q_full() and v_full(), after every joint. A foot frame's frame_pose() is then the sole's.
/// Defaults: the virtual bush joints of JSK's humanoid simulation models (start-jsk/
/// rtmros_choreonoid, hrpsys_choreonoid/src/JAXONCustomizer.cpp: 2.5e3 N m/rad, 2.5 N m s/rad),
/// the HRP-2/HRP-4 foot bush structure (roll and pitch bush joints), not values identified here.
struct AnkleFlexibility {
  bool enabled = false;
  double stiffness_nm_per_rad = 2.5e3;  ///< k, every axis, finite, > 0
  double damping_nms_per_rad = 2.5;     ///< d, every axis, finite, >= 0
  /// m_s [kg], finite, > 0, less than the ankle link's mass, with m_s r^2 no more than the link's
  /// central inertia can spare (the rest must stay a physical inertia).
  double sole_mass_kg = 0.1;
  double sole_gyration_radius_m = 0.05;  ///< r [m], finite, > 0
};

/// Everything the plant needs besides the robot.
struct PlantOptions {
  double dt_s = 0.005;  ///< control period (one tick) [s], finite, > 0
  /// Integration method. Default chosen by bench_plant_stiffness (docs/plants.md, "Integrators
  /// on stiff robots"): at equal accuracy (1e-6 on q) CVODE BDF was the fastest method on every
  /// case measured (arm7 and iiwa14 with and without joint friction, a small-inertia wrist,
  /// JVRC-1 on welded, compliant and unilateral feet), and 1.7 (arm7 without friction) to 177
  /// (a small-inertia wrist) times faster than CVODE Adams.
  PlantIntegrator integrator = PlantIntegrator::kCvodeBdf;
  double rtol = 1e-8;   ///< relative tolerance (> 0); Simbody RKM: its accuracy
  double atol = 1e-10;  ///< absolute tolerance on every state entry (> 0); not used by RKM
  /// Largest internal step [s], >= 0; 0: none. SUNDIALS methods only.
  double max_step_s = 0;
  /// First internal step after each restart [s], >= 0; 0: the solver's estimate. SUNDIALS
  /// methods only (RKM starts each tick with the step it predicted at the last one).
  double initial_step_s = 0;
  /// Accuracy of the projection onto the constraints after each tick (> 0); Simbody RKM: its
  /// constraint tolerance.
  double constraint_tolerance = 1e-10;
  ServoParameters servo;
  ContactParameters contacts;
  AnkleFlexibility ankle;          ///< off by default; needs contacts with feet
  bool use_joint_damping = true;   ///< apply the URDF viscous damping b_j
  bool use_joint_friction = true;  ///< apply the URDF Coulomb friction c_j
  /// Regularisation velocity v_s of the friction's tanh [rad/s or m/s], finite, > 0.
  double friction_velocity = 0.01;
};

/// Work done by the integrator.
struct PlantCounters {
  long steps = 0;      ///< accepted internal steps
  long rhs_evals = 0;  ///< right-hand-side evaluations (Simbody RKM: realizations)
  /// Jacobians formed by difference quotients (CVODE BDF, ARKODE DIRK; each costs one
  /// right-hand side per state, counted in rhs_evals)
  long jacobian_evals = 0;
  long failed_steps = 0;  ///< error-test and convergence failures
  /// Ticks that restarted the integrator at t_k (Simbody RKM: every tick; SUNDIALS: every tick
  /// but those that continue over a continuous cubic reference).
  long restarts = 0;
};

/// Motion of a point S fixed on a frame (a sensor's mounting), world frame, at one state.
struct StationMotion {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< X_WS: the sensor frame in the world
  Eigen::Vector3d angular_velocity_radps = Eigen::Vector3d::Zero();  ///< omega of the body [rad/s]
  Eigen::Vector3d linear_velocity_mps = Eigen::Vector3d::Zero();     ///< velocity of S [m/s]
  Eigen::Vector3d angular_acceleration_radps2 = Eigen::Vector3d::Zero();  ///< [rad/s^2]
  Eigen::Vector3d linear_acceleration_mps2 =
      Eigen::Vector3d::Zero();  ///< acceleration of S [m/s^2]
};

/// How a tick ended.
enum class StepStatus {
  kOk,                 ///< the plant is at t_{k+1}
  kIntegratorFailure,  ///< the integrator failed; the plant stays at t_k (message() says why)
};

/// The plant. Not copyable; movable. Not thread-safe: one instance per thread.
class MultibodyPlant {
 public:
  /// Builds the Simbody system of `tree` with the actuator layer and the contacts. Throws
  /// core::InvalidInput naming the option ("dt", "rtol", "atol", "max_step", "initial_step",
  /// "constraint_tolerance", "friction_velocity", "servo.kp", "servo.kd", "servo.effort_limit",
  /// "contacts.feet", "contacts.stiffness", "contacts.damping", "contacts.rotational_stiffness",
  /// "contacts.rotational_damping", "ankle.stiffness", "ankle.damping", "ankle.sole_mass",
  /// "ankle.sole_gyration_radius", and for the unilateral model the names of
  /// validate_unilateral_contact()) when out of range, "ankle" when enabled without feet, and
  /// "contacts.feet" for an unknown frame or contacts without feet. The plant is at the neutral
  /// configuration, at rest, at t = 0.
  MultibodyPlant(const KinematicTree& tree, const PlantOptions& options);
  ~MultibodyPlant();
  MultibodyPlant(MultibodyPlant&&) noexcept;
  MultibodyPlant& operator=(MultibodyPlant&&) noexcept;
  MultibodyPlant(const MultibodyPlant&) = delete;
  MultibodyPlant& operator=(const MultibodyPlant&) = delete;

  /// Restarts at tick 0, time t0_s, from (q, v) (sizes nq(), nv(); a floating base's quaternion
  /// is normalised). Welded or compliant feet are anchored where the feet are in q; (q, v) are
  /// then projected onto the constraints (v loses the feet's velocity). Throws
  /// core::InvalidInput ("q", "v", "t0") on a wrong size or a non-finite entry. Resets the
  /// counters and holds a zero command (torque mode) or q* = q, v* = v (position mode).
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& v,
             double t0_s = 0);

  /// Advances one tick holding `command` (size joints().size()): tau in torque mode, q* in
  /// position mode (with v* = 0). Throws core::InvalidInput ("command") on a wrong size or a
  /// non-finite entry.
  [[nodiscard]] StepStatus step(const Eigen::Ref<const Eigen::VectorXd>& command);
  /// Position mode: advances one tick tracking q* and v* (sizes joints().size()). Throws
  /// core::InvalidInput ("q_star", "v_star") on a wrong size or a non-finite entry and
  /// std::logic_error in torque mode.
  [[nodiscard]] StepStatus step(const Eigen::Ref<const Eigen::VectorXd>& q_star,
                                const Eigen::Ref<const Eigen::VectorXd>& v_star);

  /// Current time t_k [s].
  double time() const;
  /// Ticks done since reset().
  long tick() const;
  /// Configuration, nq() entries (RobotModel's layout).
  const Eigen::VectorXd& q() const;
  /// Generalised velocity, nv() entries (RobotModel's layout).
  const Eigen::VectorXd& v() const;
  int nq() const;
  int nv() const;
  /// The moving joints with a coordinate, in coordinate order: the command has one entry per
  /// joint. Mimic followers are not among them: they are held at multiplier * q_leader + offset
  /// by a constraint (Simbody's CoordinateCoupler, projected after every tick to
  /// constraint_tolerance), are not actuated, and feel their own URDF damping and friction.
  const std::vector<core::JointInfo>& joints() const;
  /// Every moving joint's coordinate and velocity, mimic followers included (Simbody's state;
  /// KinematicTree::nq_full entries at TreeBody::full_q_index, nv_full at full_v_index), then,
  /// with ankle flexibility, the three bushing angles [rad] (rates [rad/s]) of each foot.
  Eigen::VectorXd q_full() const;
  Eigen::VectorXd v_full() const;

  /// Actuator effort tau_act [N m or N] (one per joint) at the current state under the held
  /// command; passive damping and friction not included.
  Eigen::VectorXd actuator_effort() const;
  /// Kinetic energy [J] at the current state.
  double kinetic_energy() const;
  /// Potential energy [J]: gravity (zero at world height 0) plus the compliant feet's springs or
  /// the unilateral corners' Hertz energy (Simbody's approximation (2/5) f_h x per corner).
  double potential_energy() const;

  /// Index of a frame (a URDF link) by name; throws core::InvalidInput("frame", name, ...).
  int frame_index(std::string_view name) const;
  /// Pose of a frame in the world at the current state.
  Eigen::Isometry3d frame_pose(int frame) const;

  /// Motion of the sensor frame S placed at X_FS in frame `frame`: its pose, the body's angular
  /// velocity and acceleration, and the velocity and acceleration of S's origin, all in the world,
  /// from Simbody's realised Acceleration stage at the current state under the held command
  /// (a_S = a_B + alpha x r + omega x (omega x r), r from the body origin to S). Gravity is
  /// -9.81 m/s^2 along z of the world. Throws std::out_of_range for a bad frame.
  StationMotion station_motion(int frame, const Eigen::Isometry3d& X_FS) const;

  /// Number of feet contacts (0 with ContactModel::kNone).
  int contact_count() const;
  /// Wrench [torque; force] [N m; N] that the ground exerts on foot i (order of
  /// ContactParameters::feet), world frame, at the foot frame's origin, at the current state
  /// under the held command (for welds: the constraint reaction of Simbody's acceleration
  /// solution; unilateral model: the sum of the corner forces). Throws std::out_of_range for a
  /// bad i.
  core::Vector6d contact_wrench(int i) const;
  /// Foot i's unilateral contact at the current state (normal force, centre of pressure,
  /// tangential-to-normal ratio, in contact or not, wrench). Throws std::logic_error unless the
  /// model is ContactModel::kUnilateral and std::out_of_range for a bad i.
  FootContact foot_contact(int i) const;

  /// Counters of the last tick (zero after reset()).
  const PlantCounters& last_tick_counters() const;
  /// Counters accumulated since reset().
  const PlantCounters& total_counters() const;
  /// Why the last step() failed (empty otherwise).
  const std::string& message() const;
  const PlantOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace odilab::plants
