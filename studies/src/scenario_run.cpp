#include "odilab/studies/scenario_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <utility>

#include "odilab/analysis/plausibility.hpp"
#include "odilab/controller/constraints/cartesian_box_constraint.hpp"
#include "odilab/controller/constraints/collision_constraint.hpp"
#include "odilab/controller/constraints/com_polygon_constraint.hpp"
#include "odilab/controller/constraints/field_of_view_constraint.hpp"
#include "odilab/controller/constraints/joint_position_constraint.hpp"
#include "odilab/controller/constraints/joint_velocity_constraint.hpp"
#include "odilab/controller/constraints/relative_velocity_constraint.hpp"
#include "odilab/controller/geometry/shape_distance.hpp"
#include "odilab/controller/tasks/com_task.hpp"
#include "odilab/controller/tasks/frame_orientation_task.hpp"
#include "odilab/controller/tasks/frame_position_task.hpp"
#include "odilab/controller/tasks/posture_task.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/json_writer.hpp"
#include "odilab/plants/simbody_robot_model.hpp"
#include "odilab/plants/unilateral_contact.hpp"
#include "odilab/studies/bound_schedule.hpp"
#include "odilab/studies/scenario_schema.hpp"
#include "odilab/studies/vector_schedule.hpp"

namespace odilab::studies {
namespace {

/// A parameter's text as JSON: a number when the whole text is one (inf as the string "inf",
/// as core::json_number writes it), else the text.
nlohmann::json parameter_json(const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (!text.empty() && end == text.c_str() + text.size()) {
    return core::json_number(value);
  }
  return text;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Vector3d vec3(const std::vector<double>& v) {
  return {v[0], v[1], v[2]};
}

Eigen::Quaterniond quaternion(const std::vector<double>& v, const std::string& name,
                              const std::string& where) {
  const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
  if (!(q.norm() > 1e-9)) {
    throw core::InvalidInput(name, "0,0,0,0", "a non-zero quaternion (w, x, y, z)").located(where);
  }
  return q.normalized();
}

/// A constraint's bound that events may replace.
struct BoundHolder {
  BoundSchedule schedule;
};

controller::BoundFunction bound_of(const std::shared_ptr<BoundHolder>& holder) {
  return [holder](double t) {
    const BoundSample b = holder->schedule.at(t);
    return controller::BoundSignal{b.value_m, b.rate_mps, b.accel_mps2};
  };
}

/// Re-throws an InvalidInput of a component located at the scenario key that caused it.
template <typename F>
decltype(auto) located(const std::string& name, const std::string& where, F&& f) {
  try {
    return f();
  } catch (const core::InvalidInput& e) {
    throw core::InvalidInput(name + " (" + e.parameter() + ")", e.value(), e.allowed())
        .located(where);
  }
}

core::CollisionShape obstacle_shape(const ObstacleSpec& o) {
  const ConfigValues& v = o.values;
  core::CollisionShape s;
  s.link = o.name;
  const std::string& shape = v.text("shape");
  s.type = shape == "sphere"    ? core::ShapeType::kSphere
           : shape == "box"     ? core::ShapeType::kBox
           : shape == "capsule" ? core::ShapeType::kCapsule
                                : core::ShapeType::kCylinder;
  if (v.has("radius")) {
    s.radius = v.number("radius");
  }
  if (v.has("length")) {
    s.length = v.number("length");
  }
  if (v.has("size")) {
    s.size = vec3(v.vector("size"));
  }
  s.placement = Eigen::Isometry3d::Identity();
  s.placement.translation() = vec3(v.vector("position"));
  s.placement.linear() =
      quaternion(v.vector("orientation"), v.name_of("orientation"), v.where("orientation"))
          .toRotationMatrix();
  return s;
}

/// The unilateral model's parameters (contacts section) and soles (the robot preset's, one per
/// foot of `contacts.feet`); checked here so that an error names the scenario key.
void unilateral_contacts(const ConfigValues& c, const RobotPreset& robot,
                         plants::ContactParameters& contacts) {
  plants::UnilateralContactParameters& u = contacts.unilateral;
  u.soles.clear();
  for (const std::string& frame : contacts.feet) {
    const auto foot = std::find_if(robot.feet.begin(), robot.feet.end(),
                                   [&](const Foot& f) { return f.frame == frame; });
    if (foot == robot.feet.end()) {
      throw core::InvalidInput("contacts.feet", frame,
                               fmt::format("a foot with a sole in the robot's preset ({})",
                                           robot.file.filename().string()))
          .located(c.has("feet") ? c.where("feet") : c.where());
    }
    const Sole& sole = foot->sole;
    u.soles.push_back({sole.x_min, sole.x_max, sole.y_min, sole.y_max, sole.z});
  }
  u.ground_height_m = c.number("ground_height");
  u.sphere_radius_m = c.number("sphere_radius");
  u.stiffness_n_per_m2 = c.number("surface_stiffness");
  u.dissipation_s_per_m = c.number("dissipation");
  u.static_friction = c.number("static_friction");
  u.dynamic_friction = c.number("dynamic_friction");
  u.viscous_friction_s_per_m = c.number("viscous_friction");
  u.transition_velocity_mps = c.number("transition_velocity");
  if (u.dynamic_friction > u.static_friction) {
    throw core::InvalidInput(
        c.name_of("dynamic_friction"), fmt::format("{}", u.dynamic_friction),
        fmt::format("a number in [0, static_friction = {}]", u.static_friction))
        .located(c.where("dynamic_friction"));
  }
  located("contacts", c.where(),
          [&] { plants::validate_unilateral_contact(u, contacts.feet.size()); });
}

std::string group_unit(const ItemType& type) {
  return type.velocity_rows ? type.unit + "/s" : type.unit;
}

}  // namespace

std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) {
    return p;
  }
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  std::size_t k = 0;
  for (const Eigen::Vector2d& q : p) {  // lower hull
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], q) <= 0) {
      --k;
    }
    hull[k++] = q;
  }
  const std::size_t lower = k + 1;
  for (auto it = p.rbegin() + 1; it != p.rend(); ++it) {  // upper hull
    while (k >= lower && cross(hull[k - 2], hull[k - 1], *it) <= 0) {
      --k;
    }
    hull[k++] = *it;
  }
  hull.resize(k - 1);
  return hull;
}

struct ScenarioRun::Impl {
  Scenario scenario;
  plants::KinematicTree tree;
  Eigen::VectorXd q0;
  std::unique_ptr<Simulation> simulation;
  std::vector<std::string> warnings;

  /// Per constraint item: its controller constraints and bound holders.
  struct ItemConstraints {
    std::string name, group;
    std::vector<int> indices;
    std::vector<std::shared_ptr<BoundHolder>> bounds;
  };
  std::vector<ItemConstraints> items;
  /// Per group (in order of first appearance): its constraint type.
  std::vector<std::pair<std::string, const ItemType*>> group_types;
  /// Per task: the controller task and its scheduled target (empty when constant).
  struct TaskState {
    const TaskSpec* spec = nullptr;
    controller::Task* task = nullptr;
    VectorSchedule target;
    bool scheduled = false;
    int frame = -1;  ///< frame_position: the frame index
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  };
  std::vector<TaskState> tasks;
  std::vector<bool> event_done;
  Eigen::VectorXd scratch;

  Impl(Scenario s, std::filesystem::path output)
      : scenario(std::move(s)), tree(scenario.tree), output_dir(std::move(output)) {
    build();
  }
  std::filesystem::path output_dir;

  int joint_count() const { return tree.floating_base ? tree.nv - 6 : tree.nv; }

  void build();
  Eigen::VectorXd initial_configuration() const;
  plants::ServoParameters servo_parameters() const;
  void add_tasks(Simulation& sim, const core::RobotModel& model);
  void add_constraints(Simulation& sim, core::RobotModel& model);
  void place_on_the_ground(const plants::ContactParameters& contacts, core::RobotModel& model);
  void add_contacts(Simulation& sim);
  void check_initial_margins(Simulation& sim);
  void before_tick(double t);
  std::vector<int> constraints_named(const std::string& name) const;
};

Eigen::VectorXd ScenarioRun::Impl::initial_configuration() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(tree.nq);
  std::map<std::string, std::pair<double, std::string>> values;  // joint -> value, where
  for (const auto& [j, v] : scenario.robot.q0) {
    values[j] = {v, scenario.robot.file.filename().string()};
  }
  const ConfigValues& init = scenario.initial_state;
  if (init.has("q")) {
    for (const auto& [j, v] : parse_name_map(init.text("q"), "initial_state.q")) {
      values[j] = {v, init.where("q")};
    }
  }
  // Joints constrained by joint_position rows must start inside their shrunk bounds.
  std::map<std::string, double> margins;
  for (const ConstraintSpec& c : scenario.constraints) {
    if (c.type != "joint_position" || !c.values.flag("enabled")) {
      continue;
    }
    const double m = c.values.number("margin");
    for (const plants::TreeBody& b : tree.bodies) {
      if (b.parent < 0 || b.kind == plants::JointKind::kFixed) {
        continue;
      }
      const bool listed = !c.values.has("joints") ||
                          std::find(c.values.list("joints").begin(), c.values.list("joints").end(),
                                    b.joint_name) != c.values.list("joints").end();
      if (listed) {
        margins[b.joint_name] = std::max(margins[b.joint_name], m);
      }
    }
  }
  for (const plants::TreeBody& b : tree.bodies) {
    if (b.parent < 0 || b.kind == plants::JointKind::kFixed) {
      continue;
    }
    const auto it = values.find(b.joint_name);
    if (b.is_mimic_follower()) {  // no coordinate of its own (q_index -1): its leader sets it
      if (it != values.end()) {
        const std::string& leader =
            tree.bodies[static_cast<std::size_t>(b.mimic_leader_body)].joint_name;
        throw core::InvalidInput("initial_state.q." + b.joint_name,
                                 core::format_number(it->second.first),
                                 fmt::format("a joint with a coordinate ({} mimics {}: set {})",
                                             b.joint_name, leader, leader))
            .located(it->second.second);
      }
      continue;
    }
    const double value = it != values.end() ? it->second.first : 0.0;
    const core::JointInfo& joint = b.joint;
    const double margin = margins.count(b.joint_name) != 0 ? margins.at(b.joint_name) : 0.0;
    if (std::isfinite(joint.lower) && std::isfinite(joint.upper) &&
        !(value >= joint.lower + margin && value <= joint.upper - margin)) {
      const std::string where = it != values.end() ? it->second.second : init.where();
      throw core::InvalidInput("initial_state.q." + b.joint_name, core::format_number(value),
                               fmt::format("a position within the joint's limits{} ([{}, {}])",
                                           margin > 0 ? " shrunk by the joint_position margin" : "",
                                           core::format_number(joint.lower + margin),
                                           core::format_number(joint.upper - margin)))
          .located(where);
    }
    q[joint.q_index] = value;
  }
  if (tree.floating_base) {
    const Eigen::Vector3d p = init.has("base_position") ? vec3(init.vector("base_position"))
                                                        : scenario.robot.base_position;
    Eigen::Quaterniond r(scenario.robot.base_orientation[0], scenario.robot.base_orientation[1],
                         scenario.robot.base_orientation[2], scenario.robot.base_orientation[3]);
    if (init.has("base_orientation")) {
      r = quaternion(init.vector("base_orientation"), "initial_state.base_orientation",
                     init.where("base_orientation"));
    }
    q.head<4>() << r.w(), r.x(), r.y(), r.z();
    q.segment<3>(4) = p;
  }
  return q;
}

plants::ServoParameters ScenarioRun::Impl::servo_parameters() const {
  const ConfigValues& p = scenario.plant;
  plants::ServoParameters servo;
  servo.mode =
      p.text("servo") == "position" ? plants::ServoMode::kPosition : plants::ServoMode::kTorque;
  servo.track_velocity = true;
  servo.interpolation = plants::parse_reference_interpolation(p.text("servo_interpolation"),
                                                              "plant.servo_interpolation");
  if (servo.mode == plants::ServoMode::kPosition) {
    // Gains of a critically damped joint seen alone at the bandwidth, with the inertia it
    // drives when the others are free, 1 / (M^-1)_jj at q0 (docs/studies.md, "Servo").
    plants::SimbodyRobotModel model(tree);
    model.set_state(q0, Eigen::VectorXd::Zero(model.nv()));
    Eigen::MatrixXd M(model.nv(), model.nv());
    model.mass_matrix(M);
    const Eigen::VectorXd inverse_diagonal = M.inverse().diagonal();
    const double f = p.has("servo_bandwidth_hz") ? p.number("servo_bandwidth_hz")
                                                 : scenario.robot.servo_bandwidth_hz;
    const double w = 2.0 * std::numbers::pi * f;
    const auto& joints = model.joints();
    servo.kp.resize(static_cast<Eigen::Index>(joints.size()));
    servo.kd.resize(servo.kp.size());
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const double inertia = 1.0 / inverse_diagonal[joints[j].v_index];
      servo.kp[static_cast<Eigen::Index>(j)] = inertia * (w * w);
      servo.kd[static_cast<Eigen::Index>(j)] = inertia * (2.0 * w);
    }
  }
  return servo;
}

void ScenarioRun::Impl::build() {
  const Scenario& s = scenario;
  const double effort_scale = s.plant.number("effort_scale");
  for (plants::TreeBody& body : tree.bodies) {
    body.joint.effort_limit *= effort_scale;  // +inf stays +inf
  }
  q0 = initial_configuration();

  SimulationSettings settings;
  settings.dt_s = s.dt();
  settings.t_end_s = s.t_end();
  const ConfigValues& p = s.plant;
  settings.plant.integrator =
      plants::parse_plant_integrator(p.text("integrator"), "plant.integrator");
  settings.plant.rtol = p.number("rtol");
  settings.plant.atol = p.number("atol");
  settings.plant.initial_step_s = p.number("initial_step");
  settings.plant.use_joint_damping = p.flag("passive_joints");
  settings.plant.use_joint_friction = p.flag("passive_joints");
  settings.plant.servo = servo_parameters();
  settings.position_reference = p.text("position_reference") == "integrated"
                                    ? PositionReference::kIntegrated
                                    : PositionReference::kMeasured;
  if (tree.floating_base) {
    const ConfigValues& c = s.contacts;
    const std::string& model = c.text("model");
    plants::ContactParameters& contacts = settings.plant.contacts;
    contacts.model = model == "weld"         ? plants::ContactModel::kWeld
                     : model == "compliant"  ? plants::ContactModel::kCompliant
                     : model == "unilateral" ? plants::ContactModel::kUnilateral
                                             : plants::ContactModel::kNone;
    if (contacts.model != plants::ContactModel::kNone) {
      if (c.has("feet")) {
        contacts.feet = c.list("feet");
      } else {
        for (const Foot& f : s.robot.feet) {
          contacts.feet.push_back(f.frame);
        }
      }
    }
    contacts.stiffness_n_per_m = c.number("stiffness");
    contacts.damping_ns_per_m = c.number("damping");
    contacts.rotational_stiffness_nm_per_rad = c.number("rotational_stiffness");
    contacts.rotational_damping_nms_per_rad = c.number("rotational_damping");
    if (contacts.model == plants::ContactModel::kUnilateral) {
      unilateral_contacts(c, s.robot, contacts);
    }
    plants::AnkleFlexibility& ankle = settings.plant.ankle;
    ankle.enabled = c.flag("ankle_flexibility");
    ankle.stiffness_nm_per_rad = c.number("ankle_stiffness");
    ankle.damping_nms_per_rad = c.number("ankle_damping");
    ankle.sole_mass_kg = c.number("ankle_sole_mass");
    ankle.sole_gyration_radius_m = c.number("ankle_sole_gyration_radius");
    if (ankle.enabled && contacts.model == plants::ContactModel::kNone) {
      throw core::InvalidInput(c.name_of("ankle_flexibility"), "1 with contacts.model none",
                               "a contact model (weld, compliant or unilateral): the bushing "
                               "joins each sole to its ankle")
          .located(c.where("ankle_flexibility"));
    }
  }
  const ConfigValues& sensor = s.sensor;
  settings.sensor.noise_sigma_m = sensor.number("noise_sigma");
  settings.sensor.quantum_m = sensor.number("quantum");
  settings.sensor.delay_ticks = static_cast<int>(sensor.integer("delay"));
  settings.sensor.seed = sensor.integer("seed");
  settings.sensor.finite_difference = sensor.text("velocity") == "fd";
  settings.sensor.lowpass_cutoff_hz = sensor.number("lowpass_hz");
  const ConfigValues& e = s.estimator;
  if (e.text("base_state") == "estimated") {
    plants::ImuParameters imu;
    imu.link = e.has("imu_link") ? e.text("imu_link") : s.robot.imu_link;
    imu.position_m =
        e.has("imu_position") ? vec3(e.vector("imu_position")) : s.robot.imu_position_m;
    if (imu.link.empty()) {
      throw core::InvalidInput("estimator.imu_link", "none",
                               "the IMU's link: imu_link, or a robot preset with an imu")
          .located(e.where());
    }
    imu.orientation_noise_rad = e.number("imu_orientation_noise");
    imu.gyro_noise_radps = e.number("imu_gyro_noise");
    imu.accel_noise_mps2 = e.number("imu_accel_noise");
    imu.rate_divisor = static_cast<int>(e.integer("imu_rate_divisor"));
    imu.seed = e.integer("imu_seed");
    settings.imu = imu;
  }
  if (p.number("model_mass_scale") != 1.0) {
    plants::ModelPerturbation perturbation;
    perturbation.mass_scale = p.number("model_mass_scale");
    settings.model_perturbation = perturbation;
  }
  const ConfigValues& c = s.controller;
  settings.controller.regularization = c.number("regularization");
  settings.controller.torque_limits = c.flag("torque_limits");
  settings.controller.fallback_decay = c.number("fallback_decay");
  settings.controller.qp.max_iterations = static_cast<int>(c.integer("qp_max_iterations"));
  settings.controller.qp.kernels = c.text("qp_kernels") == "auto"
                                       ? controller::qp::Settings::Kernels::Auto
                                       : controller::qp::Settings::Kernels::Baseline;
  settings.controller.max_dumps = static_cast<int>(c.integer("qp_max_dumps"));
  if (c.has("qp_dump") && !output_dir.empty()) {
    settings.controller.dump_folder = output_dir / c.text("qp_dump");
  }
  simulation = located("plant", s.plant.where(),
                       [&] { return std::make_unique<Simulation>(tree, settings); });
  Simulation& sim = *simulation;
  core::RobotModel& model = sim.model();
  model.set_state(q0, Eigen::VectorXd::Zero(model.nv()));
  if (settings.plant.contacts.model == plants::ContactModel::kUnilateral &&
      !s.initial_state.has("base_position")) {
    place_on_the_ground(settings.plant.contacts, model);
  }
  add_contacts(sim);
  add_tasks(sim, model);
  add_constraints(sim, model);
  sim.reset(q0, Eigen::VectorXd::Zero(model.nv()));
  check_initial_margins(sim);
  event_done.assign(s.events.size(), false);
}

void ScenarioRun::Impl::place_on_the_ground(const plants::ContactParameters& contacts,
                                            core::RobotModel& model) {
  // Unilateral feet start touching the ground: the base moves along the ground normal n until
  // the lowest sole corner (the lowest point of its sphere) is on the plane n . p = h.
  const plants::UnilateralContactParameters& u = contacts.unilateral;
  const Eigen::Vector3d n = u.ground_normal.normalized();
  double lowest = kInf;
  for (std::size_t i = 0; i < contacts.feet.size(); ++i) {
    const Eigen::Isometry3d pose = model.frame_pose(model.frame_index(contacts.feet[i]));
    const plants::SoleRectangle& sole = u.soles[i];
    for (const double x : {sole.x_min, sole.x_max}) {
      for (const double y : {sole.y_min, sole.y_max}) {
        lowest = std::min(lowest, n.dot(pose * Eigen::Vector3d(x, y, sole.z)));
      }
    }
  }
  q0.segment<3>(4) -= (lowest - u.ground_height_m) * n;
  model.set_state(q0, Eigen::VectorXd::Zero(model.nv()));
}

void ScenarioRun::Impl::add_contacts(Simulation& sim) {
  if (!tree.floating_base || scenario.contacts.text("model") == "none") {
    return;
  }
  const ConfigValues& c = scenario.contacts;
  std::vector<std::string> feet;
  if (c.has("feet")) {
    feet = c.list("feet");
  } else {
    for (const Foot& f : scenario.robot.feet) {
      feet.push_back(f.frame);
    }
  }
  for (const std::string& frame : feet) {
    const auto foot = std::find_if(scenario.robot.feet.begin(), scenario.robot.feet.end(),
                                   [&](const Foot& f) { return f.frame == frame; });
    if (foot == scenario.robot.feet.end()) {
      throw core::InvalidInput("contacts.feet", frame,
                               fmt::format("a foot with a sole in the robot's preset ({})",
                                           scenario.robot.file.filename().string()))
          .located(c.where("feet"));
    }
    controller::Contact contact;
    contact.frame = frame;
    contact.points = foot->sole.corners();
    contact.friction = c.number("friction");
    contact.generators = static_cast<int>(c.integer("generators"));
    contact.gamma = c.number("stabilization");
    located("contacts", c.where(), [&] { sim.controller().add_contact(contact); });
  }
}

void ScenarioRun::Impl::add_tasks(Simulation& sim, const core::RobotModel& model) {
  for (const TaskSpec& t : scenario.tasks) {
    const ConfigValues& v = t.values;
    const controller::TaskGains gains{v.number("weight"), v.number("stiffness"),
                                      v.number("damping")};
    TaskState state;
    state.spec = &t;
    const std::string frame = v.has("frame") ? v.text("frame") : scenario.robot.end_effector;
    if (t.type == "frame_position" || t.type == "com") {
      Eigen::Vector3d initial;
      if (t.type == "com") {
        initial = model.com();
      } else {
        state.frame = model.frame_index(frame);
        state.offset = vec3(v.vector("offset"));
        initial = model.frame_pose(state.frame) * state.offset;
      }
      state.target = v.has("target")
                         ? VectorSchedule::parse(v.text("target"), 3, v.name_of("target"))
                         : VectorSchedule::constant(initial);
      state.scheduled = !state.target.is_constant();
      const Eigen::Vector3d target0 = state.target.at(0.0);
      state.task = located(v.name_of("frame"), v.where(), [&]() -> controller::Task* {
        if (t.type == "com") {
          return &sim.add_task(std::make_unique<controller::ComTask>(model, target0, gains, t.name),
                               "m");
        }
        return &sim.add_task(std::make_unique<controller::FramePositionTask>(
                                 model, frame, target0, gains, vec3(v.vector("offset")), t.name),
                             "m");
      });
    } else if (t.type == "frame_orientation") {
      const Eigen::Matrix3d target =
          v.has("target") ? quaternion(v.vector("target"), v.name_of("target"), v.where("target"))
                                .toRotationMatrix()
                          : model.frame_pose(model.frame_index(frame)).linear();
      state.task = located(v.name_of("frame"), v.where(), [&]() -> controller::Task* {
        return &sim.add_task(
            std::make_unique<controller::FrameOrientationTask>(model, frame, target, gains, t.name),
            "rad");
      });
    } else {  // posture
      Eigen::VectorXd target(static_cast<Eigen::Index>(model.joints().size()));
      for (std::size_t j = 0; j < model.joints().size(); ++j) {
        target[static_cast<Eigen::Index>(j)] = q0[model.joints()[j].q_index];
      }
      if (v.has("target")) {
        for (const auto& [name, value] : parse_name_map(v.text("target"), v.name_of("target"))) {
          for (std::size_t j = 0; j < model.joints().size(); ++j) {
            if (model.joints()[j].name == name) {
              target[static_cast<Eigen::Index>(j)] = value;
            }
          }
        }
      }
      state.task = located(v.name_of("target"), v.where(), [&]() -> controller::Task* {
        return &sim.add_task(
            std::make_unique<controller::PostureTask>(model, target, gains, t.name), "rad");
      });
    }
    tasks.push_back(std::move(state));
  }
}

void ScenarioRun::Impl::add_constraints(Simulation& sim, core::RobotModel& model) {
  const ScenarioSchema& schema = scenario_schema();
  std::map<std::string, core::CollisionShape> obstacles;
  for (const ObstacleSpec& o : scenario.obstacles) {
    obstacles[o.name] = obstacle_shape(o);
  }
  int index = static_cast<int>(sim.controller().constraints().size());
  for (const ConstraintSpec& c : scenario.constraints) {
    const ConfigValues& v = c.values;
    const ItemType* type = schema.constraints.find(c.type);
    ItemConstraints item{c.name, c.group, {}, {}};
    const std::string unit = type->unit;
    for (const std::string& w :
         analysis::plausibility_warnings(c.formulation, scenario.dt(), unit)) {
      warnings.push_back(fmt::format("constraint {}: {}", c.name, w));
    }
    const auto add = [&](std::unique_ptr<controller::Constraint> constraint) {
      located("constraints." + c.name + ".formulation", v.where(),
              [&] { sim.add_constraint(std::move(constraint), c.formulation, unit, c.group); });
      item.indices.push_back(index++);
    };
    const auto holder = [&](const std::string& key) {
      auto h = std::make_shared<BoundHolder>();
      h->schedule = BoundSchedule::parse(v.text(key), v.name_of(key));
      item.bounds.push_back(h);
      return h;
    };
    if (c.type == "collision" || c.type == "relative_velocity") {
      const bool collision = c.type == "collision";
      const std::shared_ptr<BoundHolder> bound = holder(collision ? "delta_min" : "bound");
      const std::string& with = v.text("with");
      for (const std::string& link : v.list("links")) {
        const std::string name = c.name + "_" + link;
        std::unique_ptr<controller::Constraint> constraint = located(
            v.name_of("links"), v.where("links"), [&]() -> std::unique_ptr<controller::Constraint> {
              const auto obstacle = obstacles.find(with);
              if (collision) {
                if (obstacle != obstacles.end()) {
                  return std::make_unique<controller::CollisionConstraint>(
                      model, link, obstacle->second, bound_of(bound), name);
                }
                return std::make_unique<controller::CollisionConstraint>(model, link, with,
                                                                         bound_of(bound), name);
              }
              if (obstacle != obstacles.end()) {
                return std::make_unique<controller::RelativeVelocityConstraint>(
                    model, link, obstacle->second, bound_of(bound), name);
              }
              return std::make_unique<controller::RelativeVelocityConstraint>(
                  model, link, with, bound_of(bound), name);
            });
        add(std::move(constraint));
      }
    } else if (c.type == "joint_position" || c.type == "joint_velocity") {
      const std::vector<std::string> joints =
          v.has("joints") ? v.list("joints") : std::vector<std::string>{};
      add(located(v.name_of(c.type == "joint_position" ? "margin" : "scale"), v.where(),
                  [&]() -> std::unique_ptr<controller::Constraint> {
                    if (c.type == "joint_position") {
                      return std::make_unique<controller::JointPositionConstraint>(
                          model, v.number("margin"), joints, c.name);
                    }
                    return std::make_unique<controller::JointVelocityConstraint>(
                        model, v.number("scale"), joints, c.name);
                  }));
    } else if (c.type == "com_polygon") {
      std::vector<Eigen::Vector2d> vertices;
      if (v.has("polygon")) {
        for (const std::vector<double>& p :
             parse_points(v.text("polygon"), 2, v.name_of("polygon"), 3)) {
          vertices.emplace_back(p[0], p[1]);
        }
      } else {
        // The conservative support polygon: the convex hull of the soles' corners at t = 0.
        std::vector<Eigen::Vector2d> corners;
        const std::vector<std::string>& feet = sim.plant().options().contacts.feet;
        for (const Foot& f : scenario.robot.feet) {
          if (std::find(feet.begin(), feet.end(), f.frame) == feet.end()) {
            continue;
          }
          const Eigen::Isometry3d pose = model.frame_pose(model.frame_index(f.frame));
          for (const Eigen::Vector3d& corner : f.sole.corners()) {
            corners.emplace_back((pose * corner).head<2>());
          }
        }
        vertices = convex_hull_2d(std::move(corners));
      }
      const std::shared_ptr<BoundHolder> margin = holder("margin");
      add(located(v.name_of("polygon"), v.has("polygon") ? v.where("polygon") : v.where(), [&] {
        return std::make_unique<controller::ComPolygonConstraint>(model, vertices, bound_of(margin),
                                                                  c.name);
      }));
    } else if (c.type == "cartesian_box") {
      const Eigen::Vector3d lower =
          v.has("lower") ? vec3(v.vector("lower")) : Eigen::Vector3d::Constant(-kInf);
      const Eigen::Vector3d upper =
          v.has("upper") ? vec3(v.vector("upper")) : Eigen::Vector3d::Constant(kInf);
      add(located(v.name_of("lower"), v.where(), [&] {
        return std::make_unique<controller::CartesianBoxConstraint>(
            model, v.text("frame"), lower, upper, c.name, vec3(v.vector("offset")));
      }));
    } else {  // field_of_view
      add(located(v.name_of("camera"), v.where(), [&] {
        return std::make_unique<controller::FieldOfViewConstraint>(
            model, v.text("camera"), vec3(v.vector("axis")), v.number("half_angle"),
            v.has("target_frame") ? v.text("target_frame") : std::string(), vec3(v.vector("point")),
            c.name);
      }));
    }
    if (!v.flag("enabled")) {
      for (const int i : item.indices) {
        sim.controller().set_constraint_enabled(i, false);
      }
    }
    if (std::none_of(group_types.begin(), group_types.end(),
                     [&](const auto& g) { return g.first == c.group; })) {
      group_types.emplace_back(c.group, type);
    }
    items.push_back(std::move(item));
  }
}

void ScenarioRun::Impl::check_initial_margins(Simulation& sim) {
  // A constraint already violated at t = 0 is allowed (a bound that starts violated is a study
  // of its own, the seed paper's Fig. 6) but said.
  core::RobotModel& model = sim.model();
  model.set_state(q0, Eigen::VectorXd::Zero(model.nv()));
  const auto& constraints = sim.controller().constraints();
  for (std::size_t i = 0; i < constraints.size(); ++i) {
    controller::Constraint& constraint = *constraints[i];
    if (constraint.kind() != controller::RowKind::kPosition ||
        !sim.controller().constraint_enabled(static_cast<int>(i))) {
      continue;
    }
    std::vector<controller::RowEvaluation> rows(static_cast<std::size_t>(constraint.size()));
    for (auto& r : rows) {
      r.jacobian = Eigen::RowVectorXd::Zero(model.nv());
    }
    constraint.evaluate(model, 0.0, rows);
    for (int r = 0; r < constraint.size(); ++r) {
      const double h =
          rows[static_cast<std::size_t>(r)].value - rows[static_cast<std::size_t>(r)].bound.value;
      if (h < 0) {
        warnings.push_back(fmt::format("constraint {} row {} starts violated: h = {} at t = 0",
                                       constraint.name(), constraint.row_name(r),
                                       core::format_number(h)));
      }
    }
  }
}

std::vector<int> ScenarioRun::Impl::constraints_named(const std::string& name) const {
  std::vector<int> out;
  for (const ItemConstraints& item : items) {
    if (item.name == name || item.group == name) {
      out.insert(out.end(), item.indices.begin(), item.indices.end());
    }
  }
  return out;
}

void ScenarioRun::Impl::before_tick(double t) {
  Simulation& sim = *simulation;
  for (std::size_t e = 0; e < scenario.events.size(); ++e) {
    const EventSpec& event = scenario.events[e];
    if (event_done[e] || t < event.t_s) {
      continue;
    }
    event_done[e] = true;
    const ConfigValues& v = event.values;
    if (event.action == "enable" || event.action == "disable") {
      for (const int i : constraints_named(v.text("constraint"))) {
        sim.controller().set_constraint_enabled(i, event.action == "enable");
      }
    } else if (event.action == "set_bound") {
      const BoundSchedule bound = BoundSchedule::parse(v.text("bound"), "events.bound");
      for (ItemConstraints& item : items) {
        if (item.name == v.text("constraint") || item.group == v.text("constraint")) {
          for (const std::shared_ptr<BoundHolder>& h : item.bounds) {
            h->schedule = bound;
          }
        }
      }
    } else {  // set_target
      for (TaskState& task : tasks) {
        if (task.spec->name != v.text("task")) {
          continue;
        }
        const std::string& type = task.spec->type;
        const std::string name = "events.target";
        if (type == "frame_position" || type == "com") {
          task.target = VectorSchedule::parse(v.text("target"), 3, name);
          task.scheduled = true;
        } else if (type == "frame_orientation") {
          const Eigen::VectorXd q = VectorSchedule::parse(v.text("target"), 4, name).at(0.0);
          static_cast<controller::FrameOrientationTask*>(task.task)->set_target(
              Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix());
        } else {
          auto* posture = static_cast<controller::PostureTask*>(task.task);
          Eigen::VectorXd target = posture->target();
          const auto& joints = sim.model().joints();
          for (const auto& [joint, value] : parse_name_map(v.text("target"), name)) {
            for (std::size_t j = 0; j < joints.size(); ++j) {
              if (joints[j].name == joint) {
                target[static_cast<Eigen::Index>(j)] = value;
              }
            }
          }
          posture->set_target(target);
        }
      }
    }
  }
  for (TaskState& task : tasks) {
    if (!task.scheduled) {
      continue;
    }
    task.target.at(t, scratch);
    const Eigen::Vector3d target = scratch.head<3>();
    if (task.spec->type == "com") {
      static_cast<controller::ComTask*>(task.task)->set_target(target);
    } else {
      static_cast<controller::FramePositionTask*>(task.task)->set_target(target);
    }
  }
}

ScenarioRun::ScenarioRun(Scenario scenario, const std::filesystem::path& output_dir)
    : impl_(std::make_unique<Impl>(std::move(scenario), output_dir)) {}
ScenarioRun::~ScenarioRun() = default;

const Scenario& ScenarioRun::scenario() const noexcept {
  return impl_->scenario;
}
Simulation& ScenarioRun::simulation() noexcept {
  return *impl_->simulation;
}
const Simulation& ScenarioRun::simulation() const noexcept {
  return *impl_->simulation;
}
const Eigen::VectorXd& ScenarioRun::q0() const noexcept {
  return impl_->q0;
}
const std::vector<std::string>& ScenarioRun::warnings() const noexcept {
  return impl_->warnings;
}

SimulationOutcome ScenarioRun::run(SimulationRunOptions options) {
  Impl& I = *impl_;
  options.before_tick = [&I](double t) { I.before_tick(t); };
  options.extra["scenario"] = I.scenario.name;
  options.amend_summary = [this](nlohmann::json& s) {
    const CaseReport r = report("");
    nlohmann::json groups = nlohmann::json::array();
    for (const GroupReport& g : r.groups) {
      groups.push_back({{"name", g.name},
                        {"type", g.type},
                        {"kind", g.kind},
                        {"unit", g.unit},
                        {"value_unit", g.value_unit},
                        {"min_h", core::json_number(g.metrics.min_h)},
                        {"max_violation", core::json_number(g.metrics.max_violation)},
                        {"time_in_violation_s", g.metrics.time_in_violation_s},
                        {"min_value", core::json_number(g.metrics.min_value)},
                        {"chattering_index", core::json_number(g.metrics.chattering)},
                        {"rate_jerk", core::json_number(g.metrics.rate_jerk)},
                        {"time_to_stop_s", core::json_number(g.metrics.time_to_stop_s)},
                        {"activations", g.metrics.activations},
                        {"active_ticks", g.metrics.active_ticks}});
      // The formulation of the group's rows, every parameter as the case ran it (the figures
      // draw its activation margin h_d or h_i).
      const auto spec =
          std::find_if(impl_->scenario.constraints.begin(), impl_->scenario.constraints.end(),
                       [&](const ConstraintSpec& c) { return c.group == g.name; });
      if (spec != impl_->scenario.constraints.end()) {
        const analysis::FormulationKind kind = analysis::kind_of(spec->formulation);
        nlohmann::json parameters = nlohmann::json::object();
        for (const core::ParameterSpec& p : analysis::parameter_specs(kind)) {
          parameters[p.name] = parameter_json(analysis::get_parameter(spec->formulation, p.name));
        }
        groups.back()["formulation"] = analysis::to_string(kind);
        groups.back()["formulation_parameters"] = std::move(parameters);
      }
    }
    s["scenario_groups"] = std::move(groups);
    s["warnings"] = impl_->warnings;
  };
  return I.simulation->run(options);
}

CaseReport ScenarioRun::report(const std::string& label) const {
  const Impl& I = *impl_;
  const Simulation& sim = *I.simulation;
  CaseReport r;
  r.label = label;
  r.ticks = sim.ticks();
  r.ticks_done = sim.tick();
  r.completed = sim.tick() == sim.ticks();
  r.qp_failures = sim.qp_failures();
  r.real_time_factor = sim.real_time_factor();
  std::vector<double> times = sim.controller_times();
  if (!times.empty()) {
    std::nth_element(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(times.size() / 2),
                     times.end());
    r.controller_median_s = times[times.size() / 2];
  }
  const auto& names = sim.group_names();
  for (std::size_t g = 0; g < names.size(); ++g) {
    GroupReport group;
    group.name = names[g];
    const auto it = std::find_if(I.group_types.begin(), I.group_types.end(),
                                 [&](const auto& t) { return t.first == names[g]; });
    const ItemType* type = it != I.group_types.end() ? it->second : nullptr;
    group.type = type != nullptr ? type->type : std::string();
    group.kind = type != nullptr ? type->group_kind : std::string();
    group.unit = type != nullptr ? group_unit(*type) : std::string();
    group.value_unit = type != nullptr ? type->unit : std::string();
    group.metrics = sim.group_metrics()[g];
    r.groups.push_back(std::move(group));
  }
  // Final errors: of the true state at the last time for the position and CoM tasks (the
  // controller's own are of the measured state a tick earlier), the controller's otherwise.
  for (std::size_t i = 0; i < I.tasks.size(); ++i) {
    TaskReport task{sim.controller().tasks()[i]->name(), sim.task_units()[i],
                    sim.task_final_errors()[i], sim.task_max_errors()[i]};
    const Impl::TaskState& state = I.tasks[i];
    if (state.spec->type == "frame_position" || state.spec->type == "com") {
      const Eigen::Vector3d target = state.target.at(sim.time()).head<3>();
      const Eigen::Vector3d x =
          state.spec->type == "com"
              ? sim.truth().com()
              : Eigen::Vector3d(sim.truth().frame_pose(state.frame) * state.offset);
      task.final_error = (target - x).norm();
    }
    r.tasks.push_back(std::move(task));
  }
  return r;
}

}  // namespace odilab::studies
