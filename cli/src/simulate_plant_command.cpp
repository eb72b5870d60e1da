/// `odilab simulate-plant URDF --servo torque|position ... --out DIR`: a passive (zero torque)
/// or PD-held run of a URDF robot as a Simbody plant integrated by SUNDIALS, writing q, v, the
/// energy and the integration counters per tick (docs/cli.md).

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "odilab/core/atomic_file.hpp"
#include "odilab/core/cancellation.hpp"
#include "odilab/core/csv_writer.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/grid.hpp"
#include "odilab/core/json_writer.hpp"
#include "odilab/core/progress.hpp"
#include "odilab/plants/loading_report.hpp"
#include "odilab/plants/multibody_plant.hpp"
#include "odilab/plants/robot_description.hpp"
#include "options.hpp"
#include "simulate_plant_contacts.hpp"
#include "urdf_loading.hpp"

namespace odilab::cli {
namespace {

namespace fs = std::filesystem;

/// Largest number of ticks of one run (10^7 ticks: 14 h at 200 Hz).
constexpr double kMaxTicks = 1e7;

std::string unit_of(core::JointType type, bool velocity) {
  if (type == core::JointType::kPrismatic) {
    return velocity ? "mps" : "m";
  }
  return velocity ? "radps" : "rad";
}

/// q_*, v_* columns in the coordinate layout of core::RobotModel (docs/conventions.md), the
/// energies, the integration counters and, per foot contact, the ground's wrench on the foot.
std::vector<std::string> state_columns(const plants::MultibodyPlant& plant, bool floating,
                                       const std::vector<std::string>& feet) {
  std::vector<std::string> columns{"t_s"};
  if (floating) {
    for (const char* c : {"qw", "qx", "qy", "qz"}) {
      columns.push_back(fmt::format("q_base_{}_1", c));
    }
    for (const char* c : {"x", "y", "z"}) {
      columns.push_back(fmt::format("q_base_{}_m", c));
    }
  }
  for (const auto& j : plant.joints()) {
    columns.push_back(fmt::format("q_{}_{}", j.name, unit_of(j.type, false)));
  }
  if (floating) {
    for (const char* c : {"wx", "wy", "wz"}) {
      columns.push_back(fmt::format("v_base_{}_radps", c));
    }
    for (const char* c : {"vx", "vy", "vz"}) {
      columns.push_back(fmt::format("v_base_{}_mps", c));
    }
  }
  for (const auto& j : plant.joints()) {
    columns.push_back(fmt::format("v_{}_{}", j.name, unit_of(j.type, true)));
  }
  for (const char* c : {"kinetic_energy_J", "potential_energy_J", "total_energy_J", "steps",
                        "rhs_evals", "failed_steps"}) {
    columns.emplace_back(c);
  }
  for (int i = 0; i < plant.contact_count(); ++i) {
    const std::string& foot = feet.at(static_cast<std::size_t>(i));
    for (const char* c : {"mx_Nm", "my_Nm", "mz_Nm", "fx_N", "fy_N", "fz_N"}) {
      columns.push_back(fmt::format("contact_{}_{}", foot, c));
    }
  }
  if (plant.options().contacts.model == plants::ContactModel::kUnilateral) {
    for (const std::string& foot : feet) {
      simulate_plant::append_foot_columns(columns, foot);
    }
  }
  return columns;
}

void append_row(std::string& out, const plants::MultibodyPlant& plant) {
  core::CsvField(plant.time()).append_to(out);
  for (const double x : plant.q()) {
    out += ',';
    core::CsvField(x).append_to(out);
  }
  for (const double x : plant.v()) {
    out += ',';
    core::CsvField(x).append_to(out);
  }
  const double kinetic = plant.kinetic_energy();
  const double potential = plant.potential_energy();
  const plants::PlantCounters& c = plant.last_tick_counters();
  for (const core::CsvField f :
       {core::CsvField(kinetic), core::CsvField(potential), core::CsvField(kinetic + potential),
        core::CsvField(c.steps), core::CsvField(c.rhs_evals), core::CsvField(c.failed_steps)}) {
    out += ',';
    f.append_to(out);
  }
  // The ground's wrench on each foot [torque; force], world frame, at the foot frame's origin.
  for (int i = 0; i < plant.contact_count(); ++i) {
    for (const double x : plant.contact_wrench(i)) {
      out += ',';
      core::CsvField(x).append_to(out);
    }
  }
  // Unilateral feet: normal force, centre of pressure, tangential ratio, in contact.
  if (plant.options().contacts.model == plants::ContactModel::kUnilateral) {
    for (int i = 0; i < plant.contact_count(); ++i) {
      simulate_plant::append_foot_values(out, plant, i);
    }
  }
  out += '\n';
}

/// One value for every joint, or one per joint.
Eigen::VectorXd per_joint(const po::variables_map& vm, const std::string& flag, double fallback,
                          std::size_t joints) {
  if (vm.count(flag) == 0U) {
    return Eigen::VectorXd::Constant(static_cast<Eigen::Index>(joints), fallback);
  }
  const std::vector<double> values = core::parse_range(flag_name(flag), vm[flag].as<std::string>());
  if (values.size() == 1) {
    return Eigen::VectorXd::Constant(static_cast<Eigen::Index>(joints), values.front());
  }
  if (values.size() != joints) {
    throw core::InvalidInput(flag_name(flag), vm[flag].as<std::string>(),
                             fmt::format("one value, or one per moving joint ({})", joints));
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(joints));
}

plants::ServoMode parse_servo(const std::string& text) {
  if (text == "torque") {
    return plants::ServoMode::kTorque;
  }
  if (text == "position") {
    return plants::ServoMode::kPosition;
  }
  throw core::InvalidInput("--servo", text, "torque (passive: zero torque) or position (PD-held)");
}

/// Renames the plant's parameter names ("dt", "servo.kp", ...) to the flags that set them.
[[noreturn]] void rethrow_as_flag(const core::InvalidInput& e) {
  static const std::vector<std::pair<std::string, std::string>> kFlags = {
      {"dt", "--dt"},       {"rtol", "--rtol"}, {"atol", "--atol"}, {"servo.kp", "--kp"},
      {"servo.kd", "--kd"}, {"q", "--q0"},      {"v", "--v0"}};
  for (const auto& [name, flag] : kFlags) {
    if (e.parameter() == name) {
      throw core::InvalidInput(flag, e.value(), e.allowed());
    }
  }
  if (const std::string flag = simulate_plant::contact_flag(e.parameter()); !flag.empty()) {
    throw core::InvalidInput(flag, e.value(), e.allowed());
  }
  throw;
}

}  // namespace

int run_simulate_plant(const Args& args) {
  po::options_description options("simulate-plant options");
  options.add_options()                                                 //
      ("urdf", po::value<std::string>()->required(), "URDF file")       //
      ("floating", po::bool_switch(), "free-floating base (7 q, 6 v)")  //
      ("servo", po::value<std::string>()->default_value("position"),
       "torque (passive run: zero command) or position (PD servo holding q0)")  //
      ("kp", po::value<std::string>(),
       "position servo gain [N m/rad], one value or one per joint (default 1000)")  //
      ("kd", po::value<std::string>(),
       "position servo damping [N m s/rad], one value or one per joint (default 50)")  //
      ("q0", po::value<std::string>(),
       "initial joint positions [rad or m], one value or one per joint with a coordinate (mimic "
       "followers excluded; default 0)")  //
      ("v0", po::value<std::string>(),
       "initial joint velocities [rad/s or m/s], one value or one per joint (default 0)")  //
      ("base-position", po::value<std::string>(),
       "initial base position X,Y,Z [m] of a floating base (default 0,0,0, or the --robot "
       "preset's)")                                                         //
      ("no-damping", po::bool_switch(), "ignore the URDF joint damping")    //
      ("no-friction", po::bool_switch(), "ignore the URDF joint friction")  //
      ("integrator", po::value<std::string>(),
       "cvode-bdf (default), cvode-adams, arkode-erk, arkode-dirk or simbody-rkm (reference)")  //
      ("rtol", po::value<std::string>(), "relative tolerance (default 1e-8)")                   //
      ("atol", po::value<std::string>(), "absolute tolerance (default 1e-10)")                  //
      ("dt", po::value<std::string>(), "control period, one tick [s] (default 0.005)")          //
      ("t-end", po::value<std::string>(), "duration [s] (default 2)")                           //
      ("progress", po::value<std::string>()->default_value("auto"), "auto, always or never")    //
      ("out", po::value<std::string>()->default_value("results/plant"),
       "output folder (plant.csv, run.json)");
  simulate_plant::add_contact_options(options);
  add_urdf_options(options, /*meshes=*/false);  // the plant uses no collision shape
  po::positional_options_description positional;
  positional.add("urdf", 1);
  po::variables_map vm;
  if (!parse_args(args, options, vm,
                  "usage: odilab simulate-plant URDF [--servo torque|position] [OPTIONS]\n"
                  "Runs the robot as a Simbody plant stepped at --dt under a zero-order hold and\n"
                  "writes q, v, the kinetic and potential energy and the integration counters\n"
                  "of every tick.",
                  &positional)) {
    return 0;
  }
  const std::string urdf = vm["urdf"].as<std::string>();
  const bool floating = vm["floating"].as<bool>();
  const plants::RobotDescription description =
      plants::load_urdf(urdf, urdf_options(vm, /*meshes=*/false));
  const plants::KinematicTree tree = plants::make_kinematic_tree(description, floating);
  if (tree.nv == 0) {
    throw core::InvalidInput("urdf", urdf,
                             "a robot with a degree of freedom (this one has no moving joint; "
                             "--floating gives its base six)");
  }
  const auto joints = static_cast<std::size_t>(tree.nv - (floating ? 6 : 0));

  plants::PlantOptions o;
  o.dt_s = number_or(vm, "dt", o.dt_s);
  o.rtol = number_or(vm, "rtol", o.rtol);
  o.atol = number_or(vm, "atol", o.atol);
  if (vm.count("integrator") != 0U) {
    o.integrator =
        plants::parse_plant_integrator(vm["integrator"].as<std::string>(), "--integrator");
  }
  o.servo.mode = parse_servo(vm["servo"].as<std::string>());
  const std::optional<studies::RobotPreset> preset = simulate_plant::robot_preset(vm);
  o.contacts = simulate_plant::contact_parameters(vm, preset);
  o.ankle = simulate_plant::ankle_flexibility(vm);
  o.use_joint_damping = !vm["no-damping"].as<bool>();
  o.use_joint_friction = !vm["no-friction"].as<bool>();
  const double t_end = number_or(vm, "t-end", 2.0);
  core::require_in_range("--t-end", t_end, 0.0, std::numeric_limits<double>::infinity());
  const core::ProgressMode progress_mode =
      core::parse_progress_mode(vm["progress"].as<std::string>(), "--progress");
  const fs::path out_dir = vm["out"].as<std::string>();

  std::optional<plants::MultibodyPlant> plant;
  Eigen::VectorXd q0;
  Eigen::VectorXd v0;
  try {
    o.servo.kp = per_joint(vm, "kp", 1000.0, joints);
    o.servo.kd = per_joint(vm, "kd", 50.0, joints);
    plant.emplace(tree, o);
    const std::size_t n = plant->joints().size();
    q0 = Eigen::VectorXd::Zero(plant->nq());
    if (floating) {
      // Identity base orientation at the origin, or the preset's base pose; --base-position.
      q0[0] = 1.0;
      if (preset) {
        q0.head<4>() = preset->base_orientation;
        q0.segment<3>(4) = preset->base_position;
      }
      if (vm.count("base-position") != 0U) {
        const std::vector<double> p =
            core::parse_range("--base-position", vm["base-position"].as<std::string>());
        if (p.size() != 3) {
          throw core::InvalidInput("--base-position", vm["base-position"].as<std::string>(),
                                   "X,Y,Z [m]");
        }
        q0.segment<3>(4) = Eigen::Vector3d(p[0], p[1], p[2]);
      }
    }
    v0 = Eigen::VectorXd::Zero(plant->nv());
    q0.tail(static_cast<Eigen::Index>(n)) = per_joint(vm, "q0", 0.0, n);
    if (preset && vm.count("q0") == 0U) {  // the preset's configuration, by joint name
      for (std::size_t j = 0; j < n; ++j) {
        for (const auto& [name, value] : preset->q0) {
          if (name == plant->joints()[j].name) {
            q0(plant->joints()[j].q_index) = value;
          }
        }
      }
    }
    v0.tail(static_cast<Eigen::Index>(n)) = per_joint(vm, "v0", 0.0, n);
    plant->reset(q0, v0);
  } catch (const core::InvalidInput& e) {
    rethrow_as_flag(e);
  }
  const double ticks_real = std::ceil(t_end / o.dt_s - 1e-9);
  if (ticks_real > kMaxTicks) {
    throw core::InvalidInput("--t-end", core::format_number(t_end),
                             fmt::format("at most {:g} ticks of --dt", kMaxTicks));
  }
  const long ticks = static_cast<long>(ticks_real);
  const std::size_t n = plant->joints().size();
  const Eigen::VectorXd hold = q0.tail(static_cast<Eigen::Index>(n));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));

  // Everything is validated: files may be created from here on.
  print_load_warnings("simulate-plant", description);
  core::install_interrupt_handler();
  core::ensure_directory(out_dir, "--out");
  core::CsvWriter csv(out_dir / "plant.csv", state_columns(*plant, floating, o.contacts.feet),
                      "--out");
  core::ProgressBar progress("simulate-plant", static_cast<std::size_t>(ticks), progress_mode,
                             "ticks");
  std::string line;
  append_row(line, *plant);
  csv.write_lines(line);
  const double energy_0 = plant->kinetic_energy() + plant->potential_energy();
  double max_energy_change = 0;
  std::string failure;
  const auto start = std::chrono::steady_clock::now();
  long done = 0;
  for (; done < ticks && !core::interrupt_token().requested(); ++done) {
    const plants::StepStatus status =
        o.servo.mode == plants::ServoMode::kPosition ? plant->step(hold, zero) : plant->step(zero);
    if (status != plants::StepStatus::kOk) {
      failure = plant->message();
      break;
    }
    line.clear();
    append_row(line, *plant);
    csv.write_lines(line);
    max_energy_change = std::max(max_energy_change, std::abs(plant->kinetic_energy() +
                                                             plant->potential_energy() - energy_0));
    progress.advance();
  }
  progress.finish();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const bool interrupted = done < ticks && failure.empty();
  const plants::PlantCounters& total = plant->total_counters();
  const char* csv_name = done == ticks ? "plant.csv" : "plant.partial.csv";
  nlohmann::json run = {{"command", "simulate-plant"},
                        {"arguments", args},
                        {"urdf", urdf},
                        {"robot", tree.name},
                        {"floating_base", floating},
                        {"nq", plant->nq()},
                        {"nv", plant->nv()},
                        {"mimic_joints", plants::mimic_report(tree)},
                        {"urdf_loading", plants::loading_report(description)},
                        {"servo", vm["servo"].as<std::string>()},
                        {"contacts", vm["contacts"].as<std::string>()},
                        {"feet", o.contacts.feet},
                        {"integrator", std::string(plants::to_string(o.integrator))},
                        {"rtol", o.rtol},
                        {"atol", o.atol},
                        {"dt_s", o.dt_s},
                        {"t_end_s", t_end},
                        {"ticks", ticks},
                        {"ticks_done", done},
                        {"interrupted", interrupted},
                        {"integrator_failure", failure},
                        {"steps", total.steps},
                        {"rhs_evals", total.rhs_evals},
                        {"failed_steps", total.failed_steps},
                        {"initial_energy_J", energy_0},
                        {"max_energy_change_J", max_energy_change},
                        {"wall_time_s", wall},
                        {"csv", csv_name}};
  if (o.contacts.model == plants::ContactModel::kUnilateral) {
    const plants::UnilateralContactParameters& u = o.contacts.unilateral;
    nlohmann::json soles = nlohmann::json::array();
    for (const plants::SoleRectangle& sole : u.soles) {
      soles.push_back(
          {{"x_m", {sole.x_min, sole.x_max}}, {"y_m", {sole.y_min, sole.y_max}}, {"z_m", sole.z}});
    }
    run["unilateral_contact"] = {{"soles", soles},
                                 {"sphere_radius_m", u.sphere_radius_m},
                                 {"ground_height_m", u.ground_height_m},
                                 {"stiffness_n_per_m2", u.stiffness_n_per_m2},
                                 {"dissipation_s_per_m", u.dissipation_s_per_m},
                                 {"static_friction", u.static_friction},
                                 {"dynamic_friction", u.dynamic_friction},
                                 {"viscous_friction_s_per_m", u.viscous_friction_s_per_m},
                                 {"transition_velocity_mps", u.transition_velocity_mps}};
  }
  if (o.ankle.enabled) {
    run["ankle_flexibility"] = {{"stiffness_nm_per_rad", o.ankle.stiffness_nm_per_rad},
                                {"damping_nms_per_rad", o.ankle.damping_nms_per_rad},
                                {"sole_mass_kg", o.ankle.sole_mass_kg},
                                {"sole_gyration_radius_m", o.ankle.sole_gyration_radius_m}};
  }
  std::error_code ignored;
  fs::remove(out_dir / (done == ticks ? "plant.partial.csv" : "plant.csv"), ignored);
  csv.commit_as(out_dir / csv_name);
  core::write_json_file(out_dir / "run.json", run);
  if (!failure.empty()) {
    fmt::print(stderr, "odilab simulate-plant: the integrator failed at t = {:g} s: {}; kept {}\n",
               plant->time(), failure, (out_dir / csv_name).string());
    return 1;
  }
  if (interrupted) {
    fmt::print(stderr, "odilab simulate-plant: interrupted after {} of {} ticks; kept {}\n", done,
               ticks, (out_dir / csv_name).string());
    return 130;
  }
  fmt::print("simulate-plant: {} ticks ({:g} s) in {:.3g} s, {} rhs evaluations -> {}\n", ticks,
             t_end, wall, total.rhs_evals, (out_dir / csv_name).string());
  return 0;
}

}  // namespace odilab::cli
