#include "odilab/studies/scenario_schema.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "odilab/analysis/formulation.hpp"
#include "odilab/plants/imu.hpp"
#include "odilab/plants/multibody_plant.hpp"
#include "odilab/plants/sensor.hpp"
#include "odilab/studies/keys.hpp"

namespace odilab::studies {
namespace {

using core::Interval;
using core::ParameterSpec;

KeyRule rule(ParameterSpec spec, std::string default_text = {},
             ValueForm form = ValueForm::kPlain) {
  KeyRule r;
  r.spec = std::move(spec);
  r.default_text = std::move(default_text);
  r.form = form;
  return r;
}

KeyRule required(ParameterSpec spec, ValueForm form = ValueForm::kPlain) {
  KeyRule r = rule(std::move(spec), {}, form);
  r.required = true;
  return r;
}

KeyRule points(std::string name, std::string description, int dimension) {
  KeyRule r =
      rule(ParameterSpec::text(std::move(name), std::move(description)), {}, ValueForm::kPoints);
  r.dimension = dimension;
  return r;
}

KeyRule node(std::string name, std::string description) {
  return rule(ParameterSpec::text(std::move(name), std::move(description)), {}, ValueForm::kNode);
}

ParameterSpec vector3(std::string name, std::string unit, std::string description) {
  return ParameterSpec::vector(std::move(name), std::move(unit), 3, Interval::any(),
                               std::move(description));
}

std::vector<core::ChoiceOption> choices(
    std::initializer_list<std::pair<const char*, const char*>> list) {
  std::vector<core::ChoiceOption> out;
  for (const auto& [name, description] : list) {
    out.push_back({name, description});
  }
  return out;
}

MapSchema top_schema() {
  return {"the file",
          "the robot, the run and the sections",
          {rule(ParameterSpec::text("name", "the scenario's name (default: the file name)")),
           rule(ParameterSpec::text("description", "one line, shown by odilab study --list")),
           required(ParameterSpec::text("robot",
                                        "a robot preset (odilab study --list shows them), a "
                                        "*.robot.yaml file or a URDF file, relative to this file")),
           rule(ParameterSpec::choice("base",
                                      choices({{"fixed", "welded to the world"},
                                               {"floating", "a free base standing on its feet"}}),
                                      "the base (default: the preset's; fixed for a URDF)")),
           rule(ParameterSpec::list("package_path",
                                    "folders searched first for package://NAME/... mesh URIs, "
                                    "relative to this file (then ROS_PACKAGE_PATH, then the "
                                    "URDF's folder and its parents)",
                                    1)),
           rule(ParameterSpec::choice(
                    "inertia",
                    choices({{"balance",
                              "raise a smallest principal moment that misses the "
                              "triangle inequality just enough, with a warning"},
                             {"strict", "refuse such an inertia"}}),
                    "what to do with a URDF inertia that no rigid body has (docs/plants.md)"),
                "balance"),
           rule(shared_key("dt"), "0.005"),
           rule(shared_key("t_end"), "3"),
           rule(analysis::formulation_kind_spec(), "adaptive"),
           rule(ParameterSpec::text("formulations", "the parameters of each formulation")
                    .with_allowed("a map of formulation name -> its keys (below)"),
                {}, ValueForm::kNode),
           node("initial_state", "the initial configuration"),
           node("contacts", "the feet of a floating base"),
           node("controller", "the task-space QP controller"),
           node("plant", "the simulated robot"),
           node("sensor", "the joint encoders"),
           node("estimator", "the floating-base estimator and its IMU"),
           node("obstacles", "fixed collision shapes of the world (a list)"),
           node("tasks", "the controller's tasks (a list)"),
           node("constraints", "the controller's constraints (a list)"),
           node("events", "timed changes (a list)"),
           rule(ParameterSpec::text("comparison", "the cases compared (the product of the axes)")
                    .with_allowed("a map of key -> list of values (below)"),
                {}, ValueForm::kNode)}};
}

MapSchema initial_state_schema() {
  KeyRule q = rule(ParameterSpec::text("q",
                                       "joint positions by name [rad or m]; joints not named "
                                       "take the preset's q0, then 0"),
                   {}, ValueForm::kNameMap);
  return {"initial_state",
          "the configuration at t = 0 (at rest)",
          {q,
           rule(vector3("base_position", "m",
                        "floating base: the base origin (default: the "
                        "preset's base_pose)")),
           rule(ParameterSpec::vector("base_orientation", "", 4, Interval::any(),
                                      "floating base: unit quaternion (w, x, y, z) (default: the "
                                      "preset's)"))}};
}

MapSchema contacts_schema() {
  // The defaults of the unilateral model and of the ankle bushing are the plant's.
  const plants::UnilateralContactParameters u;
  const plants::AnkleFlexibility a;
  const auto text = [](double x) { return fmt::format("{}", x); };
  return {
      "contacts",
      "the feet of a floating base: held in the plant, friction cones in the controller",
      {rule(ParameterSpec::choice("model",
                                  choices({{"weld", "each foot welded where it is at t = 0"},
                                           {"compliant",
                                            "each foot held by a stiff 6-D "
                                            "spring-damper"},
                                           {"unilateral",
                                            "compliant spheres at the sole corners against a "
                                            "half-space, with Coulomb friction: a foot can "
                                            "lift, tip and slide"},
                                           {"none", "no contact (the robot falls)"}}),
                                  "the plant's contact model"),
            "weld"),
       rule(ParameterSpec::list("feet", "the foot frames (default: the preset's feet)", 1)),
       rule(ParameterSpec::number("friction", "", Interval::positive(),
                                  "Coulomb coefficient of the controller's friction cones"),
            "0.7"),
       rule(ParameterSpec::integer("generators", 3, 64, "edges of each linearised friction cone"),
            "4"),
       rule(ParameterSpec::number("stabilization", "1/s", Interval::nonnegative(),
                                  "gain gamma of the contact equality Xdd + gamma Xd = 0"),
            "10"),
       rule(ParameterSpec::number("stiffness", "N/m", Interval::positive(),
                                  "compliant model: translational stiffness"),
            "1e6"),
       rule(ParameterSpec::number("damping", "N s/m", Interval::nonnegative(),
                                  "compliant model: translational damping"),
            "3000"),
       rule(ParameterSpec::number("rotational_stiffness", "N m/rad", Interval::positive(),
                                  "compliant model: rotational stiffness"),
            "1e4"),
       rule(ParameterSpec::number("rotational_damping", "N m s/rad", Interval::nonnegative(),
                                  "compliant model: rotational damping"),
            "100"),
       // The unilateral model (plants::UnilateralContactParameters; docs/plants.md argues the
       // defaults). The soles are the robot preset's.
       rule(ParameterSpec::number("ground_height", "m", Interval::any(),
                                  "unilateral model: height of the ground plane"),
            text(u.ground_height_m)),
       rule(ParameterSpec::number("sphere_radius", "m", Interval::positive(),
                                  "unilateral model: radius of each sole corner's sphere"),
            text(u.sphere_radius_m)),
       rule(ParameterSpec::number("surface_stiffness", "N/m^2", Interval::positive(),
                                  "unilateral model: Hunt-Crossley stiffness of the contact"),
            text(u.stiffness_n_per_m2)),
       rule(ParameterSpec::number("dissipation", "s/m", Interval::nonnegative(),
                                  "unilateral model: Hunt-Crossley dissipation"),
            text(u.dissipation_s_per_m)),
       rule(ParameterSpec::number("static_friction", "", Interval::nonnegative(),
                                  "unilateral model: the ground's static friction coefficient "
                                  "(the controller's cones use `friction`)"),
            text(u.static_friction)),
       rule(ParameterSpec::number("dynamic_friction", "", Interval::nonnegative(),
                                  "unilateral model: dynamic friction coefficient, <= "
                                  "static_friction"),
            text(u.dynamic_friction)),
       rule(ParameterSpec::number("viscous_friction", "s/m", Interval::nonnegative(),
                                  "unilateral model: viscous friction coefficient"),
            text(u.viscous_friction_s_per_m)),
       rule(ParameterSpec::number("transition_velocity", "m/s", Interval::positive(),
                                  "unilateral model: slip speed where friction reaches its "
                                  "dynamic value (stick-slip regularisation)"),
            text(u.transition_velocity_mps)),
       // Ankle flexibility (plants::AnkleFlexibility): in the plant only.
       rule(ParameterSpec::flag("ankle_flexibility",
                                "a rotational bushing between each sole and its ankle, in the "
                                "plant only (the controller's model does not know it)"),
            "0"),
       rule(ParameterSpec::number("ankle_stiffness", "N m/rad", Interval::positive(),
                                  "ankle bushing: stiffness about every axis"),
            text(a.stiffness_nm_per_rad)),
       rule(ParameterSpec::number("ankle_damping", "N m s/rad", Interval::nonnegative(),
                                  "ankle bushing: damping about every axis"),
            text(a.damping_nms_per_rad)),
       rule(ParameterSpec::number("ankle_sole_mass", "kg", Interval::positive(),
                                  "ankle bushing: mass of the sole body taken from the ankle "
                                  "link"),
            text(a.sole_mass_kg)),
       rule(ParameterSpec::number("ankle_sole_gyration_radius", "m", Interval::positive(),
                                  "ankle bushing: radius of gyration of the sole body"),
            text(a.sole_gyration_radius_m))}};
}

MapSchema controller_schema() {
  return {
      "controller",
      "the 200 Hz task-space QP controller (eq. 14)",
      {rule(ParameterSpec::number("regularization", "", Interval::positive(),
                                  "eps of eq. 14 on every decision variable"),
            "1e-6"),
       rule(ParameterSpec::flag("torque_limits", "bound tau by the URDF effort limits (eq. 3)"),
            "1"),
       rule(ParameterSpec::number("fallback_decay", "", Interval::closed(0, 1),
                                  "a failed QP's fallback: vdot = decay * previous vdot"),
            "0.5"),
       rule(ParameterSpec::integer("qp_max_iterations", 1, 1'000'000, "active-set changes per QP"),
            "1000"),
       rule(ParameterSpec::choice(
                "qp_kernels",
                choices({{"auto", "AVX2 with FMA where the CPU has them"},
                         {"baseline", "x86-64 SSE2 kernels, the same bits on every machine"}}),
                "the QP solver's dense kernels"),
            "auto"),
       rule(ParameterSpec::text("qp_dump",
                                "folder (relative to the case's output folder) for "
                                "the QPs that fail, in odilab qp's format")),
       rule(ParameterSpec::integer("qp_max_dumps", 0, 1'000'000,
                                   "at most this many QP files per case"),
            "10")}};
}

MapSchema plant_schema() {
  return {
      "plant",
      "the simulated robot (Simbody, integrated by SUNDIALS)",
      {rule(ParameterSpec::choice(
                "servo",
                choices({{"position", "q* from the QP's accelerations, tracked by a stiff PD"},
                         {"torque", "tau* applied"}}),
                "the actuators"),
            "position"),
       rule(ParameterSpec::choice(
                "position_reference",
                choices({{"integrated", "q*, v* integrate the QP's accelerations on themselves"},
                         {"measured", "q*, v* from the measured state each tick"}}),
                "what the position servo is sent"),
            "integrated"),
       rule(ParameterSpec::number("servo_bandwidth_hz", "Hz", Interval::closed(0.1, 1000),
                                  "position-servo bandwidth: kp_j = m_j w^2, kd_j = 2 m_j w "
                                  "(default: the preset's)")),
       rule(
           ParameterSpec::choice("servo_interpolation",
                                 choices({{"cubic", "the Hermite curve between consecutive q*, v*"},
                                          {"hold", "q*, v* held over each tick"}}),
                                 "the position servo's reference inside a tick"),
           "cubic"),
       rule(ParameterSpec::choice(
                "integrator",
                choices({{"cvode-adams", "CVODE Adams-Moulton"},
                         {"cvode-bdf", "CVODE BDF (stiff)"},
                         {"arkode-erk", "ARKODE explicit Runge-Kutta"},
                         {"arkode-dirk", "ARKODE diagonally implicit Runge-Kutta (stiff)"},
                         {"simbody-rkm", "Simbody's Runge-Kutta-Merson"}}),
                "the plant's integrator"),
            "cvode-bdf"),
       rule(shared_key("rtol"), "1e-4"), rule(shared_key("atol"), "1e-6"),
       rule(ParameterSpec::number("initial_step", "s", Interval::nonnegative(),
                                  "first internal step after a restart; 0: the solver's estimate"),
            "0"),
       rule(ParameterSpec::number("effort_scale", "", Interval{0, 1, true, false},
                                  "the URDF effort limits times this, in plant and controller"),
            "1"),
       rule(ParameterSpec::number("model_mass_scale", "", Interval::positive(),
                                  "the controller model's masses times this (model mismatch)"),
            "1"),
       rule(ParameterSpec::flag("passive_joints",
                                "the plant applies the URDF joint damping and friction, which "
                                "the controller's model does not know"),
            "1")}};
}

MapSchema sensor_schema() {
  return {"sensor",
          "the joint encoders (a floating base is read exactly)",
          {rule(shared_key("noise_sigma"), "0"), rule(shared_key("quantum"), "0"),
           rule(shared_key("delay"), "0"), rule(shared_key("seed"), "1"),
           rule(shared_key("velocity"), "fd"), rule(shared_key("lowpass_hz"), "0")}};
}

MapSchema estimator_schema() {
  return {
      "estimator",
      "what the controller reads of a floating base: the truth, or the kinematic-inertial "
      "estimate from an IMU and the feet in contact (docs/plants.md, \"Base estimator\")",
      {rule(ParameterSpec::choice(
                "base_state",
                choices({{"truth", "the plant's base state, exactly"},
                         {"estimated", "tilt from the IMU, the rest from the feet's kinematics"}}),
                "the base state the controller sees"),
            "truth"),
       rule(ParameterSpec::text("imu_link", "the IMU's link (default: the preset's imu)")),
       rule(ParameterSpec::vector("imu_position", "m", 3, Interval::any(),
                                  "the IMU's position in its link (default: the preset's)")),
       rule(ParameterSpec::number("imu_orientation_noise", "rad",
                                  Interval::closed(0, plants::kMaxImuOrientationNoise),
                                  "standard deviation of the IMU's orientation noise per axis"),
            "0"),
       rule(ParameterSpec::number("imu_gyro_noise", "rad/s",
                                  Interval::closed(0, plants::kMaxImuGyroError),
                                  "standard deviation of the IMU's rate noise per axis"),
            "0"),
       rule(ParameterSpec::number("imu_accel_noise", "m/s^2",
                                  Interval::closed(0, plants::kMaxImuAccelError),
                                  "standard deviation of the IMU's specific-force noise per axis"),
            "0"),
       rule(ParameterSpec::integer("imu_rate_divisor", 1, plants::kMaxImuRateDivisor,
                                   "one IMU sample every this many ticks (held in between)"),
            "1"),
       rule(ParameterSpec::integer("imu_seed", 0, std::numeric_limits<std::uint64_t>::max(),
                                   "seed of the IMU's noise generator"),
            "1")}};
}

ListSchema obstacles_schema() {
  ListSchema l;
  l.name = "obstacles";
  l.description = "fixed collision shapes of the world, named for the collision constraints";
  l.type_key = "shape";
  l.common = {
      required(ParameterSpec::choice(
          "shape", choices({{"sphere", ""}, {"box", ""}, {"capsule", ""}, {"cylinder", ""}}),
          "the shape")),
      required(ParameterSpec::text("name", "the obstacle's name")),
      rule(vector3("position", "m", "the shape's centre in the world"), "0,0,0"),
      rule(ParameterSpec::vector("orientation", "", 4, Interval::any(),
                                 "unit quaternion (w, x, y, z); the axis of capsules and "
                                 "cylinders is the local z"),
           "1,0,0,0")};
  const auto radius =
      required(ParameterSpec::number("radius", "m", Interval::positive(), "radius"));
  const auto length = required(
      ParameterSpec::number("length", "m", Interval::nonnegative(), "length along the local z"));
  l.types = {
      {"sphere",
       "a sphere",
       {radius},
       "- shape: sphere\n  name: ball\n  radius: 0.07\n  position: [0.45, 0, 0.33]\n",
       {},
       {},
       false},
      {"box",
       "a box",
       {required(ParameterSpec::vector("size", "m", 3, Interval::positive(),
                                       "edge lengths along the local x, y, z"))},
       "- shape: box\n  name: table\n  size: [0.8, 1.2, 0.05]\n  position: [0.6, 0, 0.4]\n",
       {},
       {},
       false},
      {"capsule",
       "a capsule (a segment swept by a sphere)",
       {radius, length},
       "- shape: capsule\n  name: bar\n  radius: 0.03\n  length: 0.5\n  position: [0.5, 0, 0.5]\n",
       {},
       {},
       false},
      {"cylinder",
       "a cylinder",
       {radius, length},
       "- shape: cylinder\n  name: post\n  radius: 0.05\n  length: 1.0\n  position: [0.5, 0.3, "
       "0.5]\n",
       {},
       {},
       false},
  };
  return l;
}

ListSchema tasks_schema() {
  ListSchema l;
  l.name = "tasks";
  l.description =
      "set-point tasks weighted in the QP's cost (eq. 14), PD law xdd* = Kp e + Kd edot";
  l.type_key = "type";
  l.common = {
      required(ParameterSpec::choice("type",
                                     choices({{"frame_position", "a point of a frame"},
                                              {"frame_orientation", "a frame's orientation"},
                                              {"com", "the centre of mass"},
                                              {"posture", "every joint"}}),
                                     "the task")),
      rule(ParameterSpec::text("name", "the task's name (default: its type)")),
      rule(ParameterSpec::number("weight", "", Interval::nonnegative(), "weight in the cost"), "1"),
      rule(ParameterSpec::number("stiffness", "1/s^2", Interval::nonnegative(), "Kp"), "10"),
      rule(ParameterSpec::number("damping", "1/s", Interval::any(),
                                 "Kd; negative: critical damping 2 sqrt(Kp)"),
           "-1")};
  KeyRule target3 = rule(ParameterSpec::text("target",
                                             "the set-point [m], constant or knots "
                                             "(default: the initial value)"),
                         {}, ValueForm::kVectorSchedule);
  target3.dimension = 3;
  const KeyRule frame = rule(
      ParameterSpec::text("frame", "the frame (a URDF link; default: the preset's end_effector)"));
  l.types = {
      {"frame_position",
       "e = p* - p of a point fixed on a frame (world frame, 3 rows)",
       {frame, target3, rule(vector3("offset", "m", "the point in the frame"), "0,0,0")},
       "- type: frame_position\n  name: ee\n  frame: tool0\n  target: [0.3, 0, 0.15]\n  "
       "stiffness: 9\n",
       {},
       {},
       false},
      {"frame_orientation",
       "e = log(R* R') of a frame (world frame, 3 rows)",
       {frame, rule(ParameterSpec::vector("target", "", 4, Interval::any(),
                                          "unit quaternion (w, x, y, z) (default: the initial "
                                          "orientation)"))},
       "- type: frame_orientation\n  frame: tool0\n  target: [1, 0, 0, 0]\n",
       {},
       {},
       false},
      {"com",
       "e = c* - c of the centre of mass (world frame, 3 rows)",
       {target3},
       "- type: com\n  target: {knots: [[0, 0.0, 0, 0.8], [2, 0.03, 0, 0.8]]}\n",
       {},
       {},
       false},
      {"posture",
       "e = q* - q of every joint",
       {rule(ParameterSpec::text("target",
                                 "joint targets by name [rad or m] (default: the "
                                 "initial configuration; joints not named keep it)"),
             {}, ValueForm::kNameMap)},
       "- type: posture\n  weight: 0.01\n  stiffness: 4\n",
       {},
       {},
       false},
  };
  return l;
}

ListSchema constraints_schema() {
  ListSchema l;
  l.name = "constraints";
  l.description =
      "the constraint rows, each turned into a bound on its acceleration by its "
      "formulation";
  l.type_key = "type";
  l.common = {
      required(ParameterSpec::choice(
          "type",
          choices({{"collision", "distance between shapes, eq. 8"},
                   {"relative_velocity", "approach speed of two shapes, eq. 23"},
                   {"joint_position", "joint bounds, eq. 5"},
                   {"joint_velocity", "joint velocity bounds, eq. 6"},
                   {"com_polygon", "centre of mass in the support polygon, eq. 7"},
                   {"cartesian_box", "a point in a box"},
                   {"field_of_view", "a point in a camera's cone, eq. 9"}}),
          "the constraint class")),
      rule(ParameterSpec::text("name", "the constraint's name (default: its type)")),
      rule(ParameterSpec::text("group",
                               "the metric group, reported together (default: the "
                               "name)")),
      rule(ParameterSpec::text("formulation",
                               "the rows' formulation (default: the file's formulation for "
                               "position rows, velocity-odi for velocity rows)")
               .with_allowed("a formulation name, or a map {type: NAME, KEY: VALUE, ...}"),
           {}, ValueForm::kNode),
      rule(ParameterSpec::flag("enabled", "in the QP from t = 0 (events enable and disable)"),
           "1")};
  const KeyRule links =
      required(ParameterSpec::list("links", "the links whose collision shapes are checked", 1));
  const KeyRule with = required(ParameterSpec::text(
      "with", "an obstacle name or a link name (self-collision): checked against each link"));
  const KeyRule delta_min = rule(ParameterSpec::text("delta_min",
                                                     "the distance bound [m], "
                                                     "constant or scheduled"),
                                 "0", ValueForm::kSchedule);
  const KeyRule joints = rule(
      ParameterSpec::list("joints", "the joints constrained (default: every joint with limits)"));
  l.types = {
      {"collision",
       "d(q) - delta_min(t) >= 0 for every shape pair of each link and `with` (eq. 8); one "
       "constraint per link, named NAME_LINK",
       {links, with, delta_min},
       "- type: collision\n  name: collision\n  links: [link4, link5, link6, link7]\n  with: "
       "ball\n  delta_min: 0.06\n  formulation: {type: adaptive, xi: 1.2}\n",
       "m",
       "distance",
       false},
      {"relative_velocity",
       "the approach velocity n'(v_b - v_a) >= bound(t) of each link and `with` (eq. 23); one "
       "constraint per link",
       {links, with,
        rule(ParameterSpec::text("bound",
                                 "the velocity bound [m/s] (< 0: the largest approach "
                                 "speed), constant or scheduled"),
             "-0.05", ValueForm::kSchedule)},
       "- type: relative_velocity\n  name: approach\n  links: [link7]\n  with: ball\n  bound: "
       "-0.05\n  formulation: {type: velocity-odi, gamma: 10}\n",
       "m",
       "velocity",
       true},
      {"joint_position",
       "q_min + margin <= q <= q_max - margin, two rows per joint with limits (eq. 5)",
       {joints, rule(ParameterSpec::number("margin", "rad or m", Interval::nonnegative(),
                                           "the URDF limits shrunk by this"),
                     "0")},
       "- type: joint_position\n  margin: 0.01\n",
       "rad",
       "joint",
       false},
      {"joint_velocity",
       "|qd| <= scale * vmax, two velocity rows per joint with a velocity limit (eq. 6)",
       {joints, rule(ParameterSpec::number("scale", "", Interval{0, 1, true, false},
                                           "the URDF velocity limits times this"),
                     "1")},
       "- type: joint_velocity\n  scale: 0.5\n  formulation: {type: velocity-odi, gamma: 20}\n",
       "rad",
       "velocity",
       true},
      {"com_polygon",
       "n_i'(c_xy - p_i) >= margin(t) for each edge of a counter-clockwise convex polygon (eq. 7)",
       {points("polygon",
               "vertices [[x, y], ...] counter-clockwise [m] (default: the convex "
               "hull of the feet's soles at t = 0)",
               2),
        rule(ParameterSpec::text("margin",
                                 "distance kept inside each edge [m], constant or "
                                 "scheduled"),
             "0", ValueForm::kSchedule)},
       "- type: com_polygon\n  margin: 0.01\n",
       "m",
       "com",
       false},
      {"cartesian_box",
       "lower <= p <= upper for a point of a frame, a row per side given",
       {required(ParameterSpec::text("frame", "the frame (a URDF link)")),
        rule(vector3("lower", "m", "the box's lower corner (absent: no lower sides)")),
        rule(vector3("upper", "m", "the box's upper corner (absent: no upper sides)")),
        rule(vector3("offset", "m", "the point in the frame"), "0,0,0")},
       "- type: cartesian_box\n  frame: tool0\n  lower: [0.1, -0.5, 0.05]\n  upper: [0.8, 0.5, "
       "1.2]\n",
       "m",
       "position",
       false},
      {"field_of_view",
       "a'(p - c)/|p - c| >= cos(half_angle): a point in the cone of a camera frame (eq. 9)",
       {required(ParameterSpec::text("camera", "the camera frame")),
        rule(vector3("axis", "", "the camera's optical axis in its frame"), "1,0,0"),
        required(ParameterSpec::number("half_angle", "rad",
                                       Interval{0, 1.5707963267948966, true, false},
                                       "half-angle of the cone")),
        rule(ParameterSpec::text("target_frame",
                                 "the frame the point is fixed on (absent: a "
                                 "world point)")),
        rule(vector3("point", "m", "the point (in target_frame, or in the world)"), "0,0,0")},
       "- type: field_of_view\n  camera: NECK_P_S\n  axis: [1, 0, 0]\n  half_angle: 0.5\n  "
       "target_frame: R_WRIST_Y_S\n",
       "1",
       "fov",
       false},
  };
  return l;
}

ListSchema events_schema() {
  ListSchema l;
  l.name = "events";
  l.description = "changes at a time of the run, applied at the first tick with t >= at";
  l.type_key = "action";
  l.common = {required(ParameterSpec::choice(
                  "action",
                  choices({{"set_target", "a task's new target"},
                           {"enable",
                            "a constraint (or every constraint of a group) enters the "
                            "QP, its rows activating afresh"},
                           {"disable", "a constraint (or group) leaves the QP"},
                           {"set_bound", "a constraint's new bound, from then on"}}),
                  "what happens")),
              required(ParameterSpec::number("at", "s", Interval::nonnegative(), "when"))};
  KeyRule target = required(
      ParameterSpec::text("target", "the new target, as the task's own target key reads it"));
  l.types = {
      {"set_target",
       "the task's target from then on (a constant)",
       {required(ParameterSpec::text("task", "the task's name")), target},
       "- action: set_target\n  at: 1.5\n  task: ee\n  target: [0.3, 0.1, 0.2]\n",
       {},
       {},
       false},
      {"enable",
       "the constraint enters the QP",
       {required(ParameterSpec::text("constraint", "a constraint's or a group's name"))},
       "- action: enable\n  at: 1.0\n  constraint: collision\n",
       {},
       {},
       false},
      {"disable",
       "the constraint leaves the QP (and its metrics pause)",
       {required(ParameterSpec::text("constraint", "a constraint's or a group's name"))},
       "- action: disable\n  at: 2.0\n  constraint: joint_position\n",
       {},
       {},
       false},
      {"set_bound",
       "the constraint's bound from then on (times of a schedule are of the run)",
       {required(ParameterSpec::text("constraint", "a constraint's or a group's name")),
        required(ParameterSpec::text("bound", "the new bound, constant or scheduled"),
                 ValueForm::kSchedule)},
       "- action: set_bound\n  at: 1.0\n  constraint: collision\n  bound: 0.08\n",
       {},
       {},
       false},
  };
  return l;
}

constexpr std::string_view kLists[] = {"obstacles", "tasks", "constraints", "events"};

void append_keys(std::string& md, const std::vector<KeyRule>& keys) {
  md += "| key | value | unit | default | description |\n|---|---|---|---|---|\n";
  for (const KeyRule& k : keys) {
    std::string value;
    if (k.form == ValueForm::kPlain) {
      value = k.spec.allowed();
      if (!k.spec.unit.empty()) {
        // The unit has its own column.
        const std::string suffix = " " + k.spec.unit;
        if (value.size() > suffix.size() &&
            value.compare(value.size() - suffix.size(), suffix.size(), suffix) == 0) {
          value.resize(value.size() - suffix.size());
        }
      }
    } else if (!k.spec.allowed_words.empty()) {
      value = k.spec.allowed_words;
    } else if (k.form == ValueForm::kNode) {
      const bool list =
          std::find(std::begin(kLists), std::end(kLists), k.spec.name) != std::end(kLists);
      value = list ? "a list of items (below)" : "a map (below)";
    } else {
      value = std::string(to_string(k.form));
    }
    const std::string def =
        k.required ? "required" : (k.default_text.empty() ? "-" : k.default_text);
    md += fmt::format("| `{}` | {} | {} | {} | {} |\n", k.spec.name, value,
                      k.spec.unit.empty() ? "-" : k.spec.unit, def, k.spec.description);
  }
}

}  // namespace

const ItemType* ListSchema::find(std::string_view type) const {
  for (const ItemType& t : types) {
    if (t.type == type) {
      return &t;
    }
  }
  return nullptr;
}

std::vector<std::string> ListSchema::type_names() const {
  std::vector<std::string> out;
  for (const ItemType& t : types) {
    out.push_back(t.type);
  }
  return out;
}

MapSchema ListSchema::item_schema(const ItemType& type) const {
  MapSchema m{name + " (" + type.type + ")", type.description, common};
  m.keys.insert(m.keys.end(), type.keys.begin(), type.keys.end());
  return m;
}

const MapSchema* ScenarioSchema::section(std::string_view name) const {
  for (const MapSchema& s : sections) {
    if (s.name == name) {
      return &s;
    }
  }
  return nullptr;
}

const ListSchema* ScenarioSchema::list(std::string_view name) const {
  for (const ListSchema* l : {&obstacles, &tasks, &constraints, &events}) {
    if (l->name == name) {
      return l;
    }
  }
  return nullptr;
}

std::string ScenarioSchema::owners_of(std::string_view key) const {
  std::vector<std::string> owners;
  if (top.find(key) != nullptr) {
    owners.emplace_back("the file's top level");
  }
  for (const MapSchema& s : sections) {
    if (s.find(key) != nullptr) {
      owners.push_back(s.name);
    }
  }
  for (const analysis::FormulationKind kind : analysis::kinds_with(key)) {
    owners.push_back("formulations." + std::string(analysis::to_string(kind)));
  }
  for (const ListSchema* l : {&obstacles, &tasks, &constraints, &events}) {
    for (const ItemType& t : l->types) {
      if (std::any_of(t.keys.begin(), t.keys.end(),
                      [&](const KeyRule& r) { return r.spec.name == key; })) {
        owners.push_back(fmt::format("{} of {} {}", l->name, l->type_key, t.type));
      }
    }
  }
  return fmt::format("{}", fmt::join(owners, ", "));
}

const ScenarioSchema& scenario_schema() {
  static const ScenarioSchema schema{
      top_schema(),
      {initial_state_schema(), contacts_schema(), controller_schema(), plant_schema(),
       sensor_schema(), estimator_schema()},
      obstacles_schema(),
      tasks_schema(),
      constraints_schema(),
      events_schema()};
  return schema;
}

std::string scenario_schema_markdown() {
  const ScenarioSchema& s = scenario_schema();
  std::string md =
      "# Scenario files\n\n"
      "<!-- Generated by `odilab study --schema` from the tables the parser uses "
      "(studies/src/scenario_schema.cpp); a test keeps this file equal to that output. -->\n\n"
      "A scenario file describes a whole robot study in YAML: the robot, its base and contacts, "
      "the initial state, the tasks, the constraints with their formulations and metric groups, "
      "the obstacles, the controller, plant and sensor, timed events and the comparison. "
      "`odilab study FILE` (or a shipped scenario's name, `odilab study --list`) runs it; "
      "`--set KEY=VALUE` and `--compare KEY=V1,V2` edit it (see \"Keys on the command line\" "
      "below). SI units throughout; a value of the form `[a, b, c]` may also be written "
      "`a,b,c`.\n\n"
      "Every unknown key, wrong type, value out of range, and frame, link or joint the robot "
      "lacks stops the run before anything is written, with one line naming the file, the line, "
      "the key and what is allowed (the nearest valid names when there are some).\n\n";
  md += "## Top level\n\n";
  append_keys(md, s.top.keys);
  md += "\n## Sections\n";
  for (const MapSchema& section : s.sections) {
    md += fmt::format("\n### `{}`: {}\n\n", section.name, section.description);
    append_keys(md, section.keys);
  }
  md +=
      "\n### `formulations`: the parameters of each formulation\n\n"
      "A map from formulation name to its keys. Each constraint uses the file's `formulation` "
      "(position rows) or velocity-odi (velocity rows) unless its own `formulation` says "
      "otherwise; a constraint's `formulation` map overrides the keys of this section for "
      "that constraint only. Defaults: the analysis defaults with h_d = h_i = 0.04 m.\n\n";
  for (const analysis::FormulationInfo& i : analysis::formulation_table()) {
    md += fmt::format("#### `{}`: {}\n\n", i.name, i.description);
    std::vector<KeyRule> keys;
    for (const core::ParameterSpec& spec : analysis::parameter_specs(i.kind)) {
      KeyRule r;
      r.spec = spec;
      r.default_text = analysis::get_parameter(analysis::default_parameters(i.kind), spec.name);
      keys.push_back(r);
    }
    append_keys(md, keys);
    md += "\n";
  }
  for (const ListSchema* l : {&s.obstacles, &s.tasks, &s.constraints, &s.events}) {
    md += fmt::format("## `{}`: {}\n\nEach item: its `{}` first, then its keys.\n\n", l->name,
                      l->description, l->type_key);
    md += "Keys of every item:\n\n";
    append_keys(md, l->common);
    for (const ItemType& t : l->types) {
      md += fmt::format("\n### {} `{}`\n\n{}.", l->type_key, t.type, t.description);
      if (!t.unit.empty()) {
        md += fmt::format(" Quantity in {}; summaries report it as a {} group{}.", t.unit,
                          t.group_kind, t.velocity_rows ? " (velocity rows)" : "");
      }
      md += "\n\n";
      if (!t.keys.empty()) {
        append_keys(md, t.keys);
        md += "\n";
      }
      md += fmt::format("```yaml\n{}:\n{}```\n", l->name, [&] {
        std::string indented;
        std::size_t start = 0;
        while (start < t.example.size()) {
          const std::size_t end = t.example.find('\n', start);
          indented += "  " + t.example.substr(start, end - start) + "\n";
          start = end == std::string::npos ? t.example.size() : end + 1;
        }
        return indented;
      }());
    }
    md += "\n";
  }
  md +=
      "## `comparison`\n\n"
      "A map from key (as on the command line) to a list of values. The cases are the product "
      "of the axes, the first slowest; `formulation: [all]` is adaptive, damper, viability and "
      "cbf. Each case runs into a subfolder named after its label, and comparison.csv and "
      "comparison.md summarise every constraint group.\n\n"
      "```yaml\ncomparison:\n  formulation: [all]\n  noise_sigma: [0, 1e-4]\n```\n\n"
      "## Keys on the command line\n\n"
      "`--set KEY=VALUE` and `--compare KEY=V1,V2,...` take a dotted path into the document, "
      "with list items named by their `name` (obstacles, tasks, constraints) or index: "
      "`plant.integrator`, `constraints.collision.delta_min`, `tasks.ee.target`, "
      "`formulations.cbf.p1`, `initial_state.q.joint2`. A bare key names the one place that "
      "has it: a top-level key (`dt`), a key of one section (`noise_sigma` is "
      "`sensor.noise_sigma`), a key of the formulation in use (`xi` is "
      "`formulations.adaptive.xi` while `formulation` is adaptive; with damper it is an error "
      "that names damper), or a key that one list item has (`delta_min` of the only collision "
      "constraint). A key that names several places is an error listing them.\n";
  return md;
}

}  // namespace odilab::studies
