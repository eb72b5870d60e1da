/// `odilab robot-info URDF [--floating] [--format text|json]`: what odilab reads from a URDF
/// file: joints with their limits, degrees of freedom, total mass, centre of mass at the
/// neutral configuration, collision shapes per link (docs/cli.md).

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "command.hpp"
#include "odilab/core/json_writer.hpp"
#include "odilab/plants/robot_description.hpp"
#include "odilab/plants/simbody_robot_model.hpp"
#include "options.hpp"

namespace odilab::cli {
namespace {

std::string joint_type_name(core::JointType type) {
  switch (type) {
    case core::JointType::kRevolute:
      return "revolute";
    case core::JointType::kContinuous:
      return "continuous";
    case core::JointType::kPrismatic:
      return "prismatic";
  }
  return "revolute";
}

std::string shape_type_name(core::ShapeType type) {
  switch (type) {
    case core::ShapeType::kSphere:
      return "sphere";
    case core::ShapeType::kBox:
      return "box";
    case core::ShapeType::kCylinder:
      return "cylinder";
    case core::ShapeType::kCapsule:
      return "capsule";
    case core::ShapeType::kMesh:
      return "mesh";
  }
  return "mesh";
}

/// "r 0.05 m", "size 0.1 0.2 0.3 m", "r 0.05 m, length 0.2 m", "file.stl (scale 1 1 1)".
std::string shape_dimensions(const core::CollisionShape& s) {
  switch (s.type) {
    case core::ShapeType::kSphere:
      return fmt::format("r {:g} m", s.radius);
    case core::ShapeType::kBox:
      return fmt::format("size {:g} {:g} {:g} m", s.size.x(), s.size.y(), s.size.z());
    case core::ShapeType::kCylinder:
    case core::ShapeType::kCapsule:
      return fmt::format("r {:g} m, length {:g} m", s.radius, s.length);
    case core::ShapeType::kMesh:
      return fmt::format("{} (scale {:g} {:g} {:g})", s.mesh_path, s.mesh_scale.x(),
                         s.mesh_scale.y(), s.mesh_scale.z());
  }
  return {};
}

nlohmann::json vector_json(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

nlohmann::json shape_json(const core::CollisionShape& s) {
  nlohmann::json out = {{"link", s.link},
                        {"type", shape_type_name(s.type)},
                        {"position_m", vector_json(s.placement.translation())}};
  const Eigen::Quaterniond rotation(s.placement.rotation());
  out["quaternion_wxyz"] = {rotation.w(), rotation.x(), rotation.y(), rotation.z()};
  switch (s.type) {
    case core::ShapeType::kSphere:
      out["radius_m"] = s.radius;
      break;
    case core::ShapeType::kBox:
      out["size_m"] = vector_json(s.size);
      break;
    case core::ShapeType::kCylinder:
    case core::ShapeType::kCapsule:
      out["radius_m"] = s.radius;
      out["length_m"] = s.length;
      break;
    case core::ShapeType::kMesh:
      out["mesh"] = s.mesh_path;
      out["scale"] = vector_json(s.mesh_scale);
      break;
  }
  return out;
}

void print_json(const plants::KinematicTree& tree, const core::RobotModel& model,
                const Eigen::Vector3d& com, const std::string& file) {
  nlohmann::json joints = nlohmann::json::array();
  for (const auto& j : model.joints()) {
    joints.push_back({{"name", j.name},
                      {"type", joint_type_name(j.type)},
                      {"q_index", j.q_index},
                      {"v_index", j.v_index},
                      {"lower", core::json_number(j.lower)},
                      {"upper", core::json_number(j.upper)},
                      {"velocity_limit", core::json_number(j.velocity_limit)},
                      {"effort_limit", core::json_number(j.effort_limit)},
                      {"damping", j.damping},
                      {"friction", j.friction}});
  }
  nlohmann::json shapes = nlohmann::json::array();
  for (const auto& s : model.collision_shapes()) {
    shapes.push_back(shape_json(s));
  }
  const nlohmann::json out = {{"robot", tree.name},
                              {"file", file},
                              {"floating_base", model.floating_base()},
                              {"nq", model.nq()},
                              {"nv", model.nv()},
                              {"joints", joints},
                              {"bodies", tree.bodies.size()},
                              {"frames", model.frame_names().size()},
                              {"total_mass_kg", model.total_mass()},
                              {"com_neutral_m", vector_json(com)},
                              {"collision_shapes", shapes}};
  std::cout << out.dump(2) << '\n';
}

void print_text(const plants::KinematicTree& tree, const core::RobotModel& model,
                const Eigen::Vector3d& com, const std::string& file) {
  fmt::print("robot        {} ({})\n", tree.name, file);
  fmt::print("base         {} (nq = {}, nv = {})\n", model.floating_base() ? "floating" : "fixed",
             model.nq(), model.nv());
  fmt::print("joints       {} moving, {} bodies after merging fixed joints, {} frames\n",
             model.joints().size(), tree.bodies.size(), model.frame_names().size());
  fmt::print("total mass   {:.6g} kg\n", model.total_mass());
  fmt::print("CoM          {:.6g} {:.6g} {:.6g} m (neutral configuration, world frame)\n", com.x(),
             com.y(), com.z());
  fmt::print("\n{:<24} {:<10} {:>3} {:>3} {:>11} {:>11} {:>9} {:>9} {:>8} {:>8}\n", "joint", "type",
             "q", "v", "lower", "upper", "velocity", "effort", "damping", "friction");
  for (const auto& j : model.joints()) {
    fmt::print(
        "{:<24} {:<10} {:>3} {:>3} {:>11.5g} {:>11.5g} {:>9.4g} {:>9.4g} {:>8.3g} {:>8.3g}\n",
        j.name, joint_type_name(j.type), j.q_index, j.v_index, j.lower, j.upper, j.velocity_limit,
        j.effort_limit, j.damping, j.friction);
  }
  fmt::print("(limits in rad, rad/s, N m for revolute joints; m, m/s, N for prismatic ones)\n");
  fmt::print("\ncollision shapes: {}\n", model.collision_shapes().size());
  std::string link;
  for (const auto& s : model.collision_shapes()) {
    if (s.link != link) {
      link = s.link;
      fmt::print("  {}\n", link);
    }
    const Eigen::Vector3d p = s.placement.translation();
    fmt::print("    {:<8} {}  at {:.4g} {:.4g} {:.4g} m\n", shape_type_name(s.type),
               shape_dimensions(s), p.x(), p.y(), p.z());
  }
}

}  // namespace

int run_robot_info(const Args& args) {
  po::options_description options("robot-info options");
  options.add_options()("urdf", po::value<std::string>()->required(), "URDF file")(
      "floating", po::bool_switch(), "give the root link a free-floating base (7 q, 6 v)")(
      "format", po::value<std::string>(), "output format: text (default) or json");
  po::positional_options_description positional;
  positional.add("urdf", 1);
  po::variables_map vm;
  if (!parse_args(args, options, vm,
                  "usage: odilab robot-info URDF [--floating] [--format text|json]\n"
                  "Prints the joints with their limits, the degrees of freedom, the total mass,\n"
                  "the centre of mass at the neutral configuration and the collision shapes.",
                  &positional)) {
    return 0;
  }
  const Format output = format(vm);
  const std::string file = vm["urdf"].as<std::string>();
  const plants::KinematicTree tree =
      plants::make_kinematic_tree(plants::load_urdf(file), vm["floating"].as<bool>());
  plants::SimbodyRobotModel model(tree);
  const Eigen::VectorXd q = model.neutral_configuration();
  model.set_state(q, Eigen::VectorXd::Zero(model.nv()));
  const Eigen::Vector3d com = model.com();
  if (output == Format::Json) {
    print_json(tree, model, com, file);
  } else {
    print_text(tree, model, com, file);
  }
  return 0;
}

}  // namespace odilab::cli
