// Reading URDF files: a TinyXML pre-pass (file order, joint types, tree shape, capsules), then
// urdfdom for the URDF semantics, then odilab's own checks of every number.
//
// The decisions where the URDF specification is silent are listed at load_urdf in
// robot_description.hpp. Capsules: urdfdom 3.0 does not know them and drops the whole
// <collision> with an error, so the pre-pass rewrites each as a <cylinder> with the same radius
// and length attributes and remembers which collisions were capsules.

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>

#include "odilab/core/error.hpp"
#include "odilab/plants/robot_description.hpp"

namespace odilab::plants {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Relative tolerance of the inertia checks (PSD, triangle inequality), times the trace.
constexpr double kInertiaRelativeTolerance = 1e-9;
constexpr const char* kUrdfSpec = "a valid URDF (https://wiki.ros.org/urdf/XML)";

/// Throws the loader's one-line error: "invalid urdf = ORIGIN: WHAT: allowed ALLOWED".
[[noreturn]] void fail(std::string_view origin, std::string_view what, std::string_view allowed) {
  throw core::InvalidInput("urdf", fmt::format("{}: {}", origin, what), std::string(allowed));
}

// ---------------------------------------------------------------------------------------------
// Pre-pass on the XML text.

/// What the pre-pass learns from the XML: urdfdom keeps links and joints in maps by name.
struct XmlOutline {
  std::string urdfdom_text;         ///< the XML handed to urdfdom (capsules rewritten as cylinders)
  std::vector<std::string> links;   ///< link names in file order
  std::vector<std::string> joints;  ///< joint names in file order
  std::set<std::pair<std::string, std::size_t>> capsules;  ///< (link, index of its <collision>)
};

std::string attribute(const TiXmlElement& element, const char* name) {
  const char* value = element.Attribute(name);
  return value == nullptr ? std::string() : std::string(value);
}

bool is_capsule(const TiXmlElement& shape) {
  return shape.ValueStr() == "capsule" || shape.ValueStr() == "drake:capsule";
}

/// Checks a capsule's radius (> 0) or length (>= 0) [m].
void check_capsule_dimension(const TiXmlElement& capsule, const char* name, bool zero_allowed,
                             std::string_view origin, std::string_view where) {
  double value = 0;
  const bool read = capsule.QueryDoubleAttribute(name, &value) == TIXML_SUCCESS;
  if (!read || !std::isfinite(value) || value < 0 || (value == 0 && !zero_allowed)) {
    fail(origin,
         fmt::format("{} <{}> has {}=\"{}\"", where, capsule.ValueStr(), name,
                     attribute(capsule, name)),
         fmt::format("a finite {} {} 0 m", name, zero_allowed ? ">=" : ">"));
  }
}

/// Replaces a capsule inside `geometry` (a <geometry> element) by a cylinder of the same radius
/// and length; returns whether there was one.
bool rewrite_capsule(TiXmlElement& geometry, std::string_view origin, std::string_view where) {
  TiXmlElement* shape = geometry.FirstChildElement();
  if (shape == nullptr || !is_capsule(*shape)) {
    return false;
  }
  check_capsule_dimension(*shape, "radius", false, origin, where);
  check_capsule_dimension(*shape, "length", true, origin, where);
  TiXmlElement cylinder("cylinder");  // the attribute text is kept: no digits lost
  cylinder.SetAttribute("radius", attribute(*shape, "radius"));
  cylinder.SetAttribute("length", attribute(*shape, "length"));
  geometry.ReplaceChild(shape, cylinder);
  return true;
}

/// Reads the links, rewriting capsules; returns whether anything was rewritten.
bool outline_links(TiXmlElement& robot, std::string_view origin, XmlOutline& outline) {
  bool rewritten = false;
  for (TiXmlElement* link = robot.FirstChildElement("link"); link != nullptr;
       link = link->NextSiblingElement("link")) {
    const std::string name = attribute(*link, "name");
    outline.links.push_back(name);
    const std::string where = fmt::format("link '{}'", name);
    for (TiXmlElement* visual = link->FirstChildElement("visual"); visual != nullptr;
         visual = visual->NextSiblingElement("visual")) {
      if (TiXmlElement* geometry = visual->FirstChildElement("geometry")) {
        rewritten |= rewrite_capsule(*geometry, origin, where);
      }
    }
    std::size_t index = 0;
    for (TiXmlElement* collision = link->FirstChildElement("collision"); collision != nullptr;
         collision = collision->NextSiblingElement("collision"), ++index) {
      TiXmlElement* geometry = collision->FirstChildElement("geometry");
      if (geometry != nullptr && rewrite_capsule(*geometry, origin, where)) {
        outline.capsules.emplace(name, index);
        rewritten = true;
      }
    }
  }
  return rewritten;
}

void check_joint_type(const std::string& name, const std::string& type, std::string_view origin) {
  static const std::set<std::string> kAccepted = {"revolute", "continuous", "prismatic", "fixed"};
  if (kAccepted.count(type) != 0) {
    return;
  }
  const bool known = type == "floating" || type == "planar";
  fail(origin,
       fmt::format("joint '{}' has {} type \"{}\"", name, known ? "unsupported" : "unknown", type),
       type == "floating"
           ? "revolute, continuous, prismatic or fixed (a floating base is chosen when the tree "
             "is built, not written as a joint)"
           : "revolute, continuous, prismatic or fixed");
}

/// Reads the joints; checks their types and that they form one tree (one root, no link the
/// child of two joints, no cycle without a root).
void outline_joints(const TiXmlElement& robot, std::string_view origin, XmlOutline& outline) {
  std::map<std::string, std::string> parent_joint;  // child link -> joint
  for (const TiXmlElement* joint = robot.FirstChildElement("joint"); joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    const std::string name = attribute(*joint, "name");
    outline.joints.push_back(name);
    check_joint_type(name, attribute(*joint, "type"), origin);
    const TiXmlElement* child = joint->FirstChildElement("child");
    if (child == nullptr) {
      continue;  // urdfdom reports it
    }
    const std::string child_link = attribute(*child, "link");
    const auto [it, inserted] = parent_joint.emplace(child_link, name);
    if (!inserted) {
      fail(origin,
           fmt::format("link '{}' is the child of two joints, '{}' and '{}' (a closed loop)",
                       child_link, it->second, name),
           "a tree: every link the child of at most one joint");
    }
  }
  std::vector<std::string> roots;
  for (const std::string& link : outline.links) {
    if (parent_joint.count(link) == 0) {
      roots.push_back(link);
    }
  }
  if (roots.empty() && !outline.links.empty()) {
    fail(origin, "no root link: every link is a joint's child (a closed loop)",
         "a tree with exactly one root link");
  }
  if (roots.size() > 1) {
    fail(origin, fmt::format("{} root links: '{}'", roots.size(), fmt::join(roots, "', '")),
         "a tree with exactly one root link (every other link the child of one joint)");
  }
}

XmlOutline outline_xml(std::string_view xml, std::string_view origin) {
  TiXmlDocument document;
  document.Parse(std::string(xml).c_str());
  if (document.Error()) {
    std::string description = document.ErrorDesc();
    if (!description.empty() && description.back() == '.') {
      description.pop_back();
    }
    fail(origin,
         fmt::format("XML parse error at line {}, column {}: {}", document.ErrorRow(),
                     document.ErrorCol(), description),
         "well-formed XML");
  }
  TiXmlElement* robot = document.RootElement();
  if (robot == nullptr || robot->ValueStr() != "robot") {
    fail(origin, "the document's root element is not <robot>", kUrdfSpec);
  }
  XmlOutline outline;
  const bool rewritten = outline_links(*robot, origin, outline);
  if (outline.links.size() > static_cast<std::size_t>(kMaxUrdfLinks)) {
    fail(origin, fmt::format("{} links", outline.links.size()),
         fmt::format("at most {} links", kMaxUrdfLinks));
  }
  outline_joints(*robot, origin, outline);
  if (rewritten) {
    TiXmlPrinter printer;
    document.Accept(&printer);
    outline.urdfdom_text = printer.CStr();
  } else {
    outline.urdfdom_text = std::string(xml);
  }
  return outline;
}

// ---------------------------------------------------------------------------------------------
// urdfdom, with its console output captured.

/// Collects the error messages console_bridge would print while installed.
class CapturedConsole final : public console_bridge::OutputHandler {
 public:
  CapturedConsole() { console_bridge::useOutputHandler(this); }
  ~CapturedConsole() override { console_bridge::restorePreviousOutputHandler(); }
  CapturedConsole(const CapturedConsole&) = delete;
  CapturedConsole& operator=(const CapturedConsole&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      errors_.push_back(text);
    }
  }
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  std::vector<std::string> errors_;
};

urdf::ModelInterfaceSharedPtr parse_with_urdfdom(const std::string& text, std::string_view origin) {
  static std::mutex console_mutex;  // console_bridge's output handler is process-wide
  const std::lock_guard<std::mutex> lock(console_mutex);
  const CapturedConsole console;
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
  if (!console.errors().empty()) {
    fail(origin, fmt::format("urdfdom: {}", fmt::join(console.errors(), "; ")), kUrdfSpec);
  }
  if (!model) {
    fail(origin, "urdfdom rejected the file", kUrdfSpec);
  }
  return model;
}

// ---------------------------------------------------------------------------------------------
// From urdfdom's model to a RobotDescription, checking every number.

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  x.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return x;
}

Eigen::Vector3d to_vector(const urdf::Vector3& v) {
  return {v.x, v.y, v.z};
}

std::string format_vector(const Eigen::Vector3d& v) {
  return fmt::format("{} {} {}", v.x(), v.y(), v.z());
}

void require_finite_pose(const Eigen::Isometry3d& x, std::string_view origin,
                         std::string_view where) {
  if (!x.matrix().allFinite()) {
    fail(origin, fmt::format("{} has a non-finite <origin>", where), "finite xyz and rpy");
  }
}

/// Checks that an inertia about the centre of mass is physically possible: finite, positive
/// semi-definite, principal moments satisfying the triangle inequality (each <= sum of the
/// others), to a relative tolerance of kInertiaRelativeTolerance times the trace.
void check_inertia(const Eigen::Matrix3d& inertia, std::string_view origin, std::string_view link) {
  const std::string values =
      fmt::format("ixx={} iyy={} izz={} ixy={} ixz={} iyz={}", inertia(0, 0), inertia(1, 1),
                  inertia(2, 2), inertia(0, 1), inertia(0, 2), inertia(1, 2));
  if (!inertia.allFinite()) {
    fail(origin, fmt::format("link '{}' has a non-finite inertia ({})", link, values),
         "finite inertia values");
  }
  const Eigen::Vector3d moments =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia, Eigen::EigenvaluesOnly)
          .eigenvalues();  // ascending
  const double tolerance = kInertiaRelativeTolerance * std::abs(moments.sum());
  if (moments(0) < -tolerance) {
    fail(origin,
         fmt::format("link '{}' has an inertia that is not positive semi-definite ({}; smallest "
                     "principal moment {} kg m^2)",
                     link, values, moments(0)),
         "a positive semi-definite inertia about the centre of mass");
  }
  if (moments(2) > moments(0) + moments(1) + tolerance) {
    fail(origin,
         fmt::format("link '{}' has an inertia violating the triangle inequality ({}; principal "
                     "moments {})",
                     link, values, format_vector(moments)),
         "principal moments with each <= the sum of the other two");
  }
}

Inertial convert_inertial(const urdf::Inertial& in, std::string_view origin,
                          std::string_view link) {
  if (!std::isfinite(in.mass) || in.mass < 0) {
    fail(origin, fmt::format("link '{}' has mass {} kg", link, in.mass), "a finite mass >= 0 kg");
  }
  Eigen::Matrix3d inertia;
  inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  check_inertia(inertia, origin, link);
  const Eigen::Isometry3d placement = to_isometry(in.origin);
  require_finite_pose(placement, origin, fmt::format("link '{}' <inertial>", link));
  Inertial out;
  out.mass_kg = in.mass;
  out.com_m = placement.translation();
  out.inertia_kgm2 = placement.linear() * inertia * placement.linear().transpose();
  return out;
}

void require_positive_dimension(double value, std::string_view what, std::string_view origin,
                                std::string_view link) {
  if (!std::isfinite(value) || value <= 0) {
    fail(origin, fmt::format("link '{}' has a collision {} of {} m", link, what, value),
         fmt::format("a finite {} > 0 m", what));
  }
}

core::CollisionShape convert_collision(const urdf::Collision& in, bool capsule,
                                       std::string_view origin, const std::string& link) {
  core::CollisionShape shape;
  shape.link = link;
  shape.placement = to_isometry(in.origin);
  require_finite_pose(shape.placement, origin, fmt::format("link '{}' <collision>", link));
  switch (in.geometry->type) {
    case urdf::Geometry::SPHERE:
      shape.type = core::ShapeType::kSphere;
      shape.radius = static_cast<const urdf::Sphere&>(*in.geometry).radius;
      require_positive_dimension(shape.radius, "sphere radius", origin, link);
      break;
    case urdf::Geometry::BOX:
      shape.type = core::ShapeType::kBox;
      shape.size = to_vector(static_cast<const urdf::Box&>(*in.geometry).dim);
      require_positive_dimension(shape.size.minCoeff(), "box size", origin, link);
      break;
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(*in.geometry);
      shape.type = capsule ? core::ShapeType::kCapsule : core::ShapeType::kCylinder;
      shape.radius = cylinder.radius;
      shape.length = cylinder.length;
      require_positive_dimension(shape.radius, "radius", origin, link);
      if (!capsule) {
        require_positive_dimension(shape.length, "cylinder length", origin, link);
      }
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(*in.geometry);
      shape.type = core::ShapeType::kMesh;
      shape.mesh_path = mesh.filename;
      shape.mesh_scale = to_vector(mesh.scale);
      if (!shape.mesh_scale.allFinite()) {
        fail(origin,
             fmt::format("link '{}' has a mesh scale {}", link, format_vector(shape.mesh_scale)),
             "a finite scale");
      }
      break;
    }
  }
  return shape;
}

LinkDescription convert_link(const urdf::Link& in, const XmlOutline& outline,
                             std::string_view origin) {
  LinkDescription out;
  out.name = in.name;
  if (in.inertial) {
    out.has_inertial = true;
    out.inertial = convert_inertial(*in.inertial, origin, in.name);
  }
  for (std::size_t i = 0; i < in.collision_array.size(); ++i) {
    const bool capsule = outline.capsules.count({in.name, i}) != 0;
    out.collisions.push_back(convert_collision(*in.collision_array[i], capsule, origin, in.name));
  }
  return out;
}

JointKind to_kind(const urdf::Joint& joint) {
  switch (joint.type) {
    case urdf::Joint::REVOLUTE:
      return JointKind::kRevolute;
    case urdf::Joint::CONTINUOUS:
      return JointKind::kContinuous;
    case urdf::Joint::PRISMATIC:
      return JointKind::kPrismatic;
    default:
      return JointKind::kFixed;  // the pre-pass rejected every other type
  }
}

/// A <limit> velocity or effort: >= 0; 0 (not given in many files) becomes +inf.
double rate_limit(double value, std::string_view what, std::string_view origin,
                  std::string_view joint) {
  if (std::isnan(value) || value < 0) {
    fail(origin, fmt::format("joint '{}' has <limit {}=\"{}\">", joint, what, value),
         fmt::format("{} >= 0 (0 means no limit)", what));
  }
  return value == 0 ? kInf : value;
}

void convert_limits(const urdf::JointLimits& limits, std::string_view origin,
                    JointDescription& joint) {
  joint.velocity_limit = rate_limit(limits.velocity, "velocity", origin, joint.name);
  joint.effort_limit = rate_limit(limits.effort, "effort", origin, joint.name);
  if (joint.kind == JointKind::kContinuous) {
    return;
  }
  if (!std::isfinite(limits.lower) || !std::isfinite(limits.upper) || limits.lower > limits.upper) {
    fail(origin,
         fmt::format(R"(joint '{}' has <limit lower="{}" upper="{}">)", joint.name, limits.lower,
                     limits.upper),
         "finite lower <= upper");
  }
  joint.has_position_limits = true;
  joint.lower = limits.lower;
  joint.upper = limits.upper;
}

void convert_dynamics(const urdf::JointDynamics& dynamics, std::string_view origin,
                      JointDescription& joint) {
  for (const auto& [what, value] :
       {std::pair<const char*, double>{"damping", dynamics.damping},
        std::pair<const char*, double>{"friction", dynamics.friction}}) {
    if (!std::isfinite(value) || value < 0) {
      fail(origin, fmt::format("joint '{}' has <dynamics {}=\"{}\">", joint.name, what, value),
           fmt::format("a finite {} >= 0", what));
    }
  }
  joint.damping = dynamics.damping;
  joint.friction = dynamics.friction;
}

void convert_axis(const urdf::Vector3& axis, std::string_view origin, JointDescription& joint) {
  const Eigen::Vector3d a = to_vector(axis);
  if (!a.allFinite() || a.norm() == 0) {
    fail(origin, fmt::format("joint '{}' has <axis xyz=\"{}\">", joint.name, format_vector(a)),
         "a finite non-zero axis (it is normalised)");
  }
  joint.axis = a.normalized();
}

JointDescription convert_joint(const urdf::Joint& in, const std::map<std::string, int>& link_index,
                               std::string_view origin) {
  JointDescription out;
  out.name = in.name;
  out.kind = to_kind(in);
  out.parent = link_index.at(in.parent_link_name);
  out.child = link_index.at(in.child_link_name);
  out.origin = to_isometry(in.parent_to_joint_origin_transform);
  require_finite_pose(out.origin, origin, fmt::format("joint '{}'", in.name));
  out.velocity_limit = kInf;
  out.effort_limit = kInf;
  if (out.kind == JointKind::kFixed) {
    return out;
  }
  convert_axis(in.axis, origin, out);
  if (in.limits) {
    convert_limits(*in.limits, origin, out);
  }
  if (in.dynamics) {
    convert_dynamics(*in.dynamics, origin, out);
  }
  return out;
}

/// Every link reachable from the root (urdfdom accepts a detached cycle next to the tree).
void check_connected(const RobotDescription& robot, std::string_view origin) {
  std::vector<std::vector<int>> children(robot.links.size());
  for (const JointDescription& joint : robot.joints) {
    children[joint.parent].push_back(joint.child);
  }
  std::vector<bool> reached(robot.links.size(), false);
  std::vector<int> stack = {robot.root};
  while (!stack.empty()) {
    const int link = stack.back();
    stack.pop_back();
    reached[link] = true;
    for (const int child : children[link]) {
      stack.push_back(child);
    }
  }
  for (std::size_t i = 0; i < reached.size(); ++i) {
    if (!reached[i]) {
      fail(origin,
           fmt::format("link '{}' is not connected to the root link '{}' (a closed loop)",
                       robot.links[i].name, robot.links[robot.root].name),
           "a tree: every link reachable from the root");
    }
  }
}

/// A link that a moving joint carries needs mass: its own <inertial> or that of a link fixed to
/// it, and a positive total.
void check_moving_bodies_have_mass(const RobotDescription& robot, std::string_view origin) {
  std::vector<std::vector<int>> fixed_children(robot.links.size());
  for (const JointDescription& joint : robot.joints) {
    if (joint.kind == JointKind::kFixed) {
      fixed_children[joint.parent].push_back(joint.child);
    }
  }
  for (const JointDescription& joint : robot.joints) {
    if (joint.kind == JointKind::kFixed) {
      continue;
    }
    bool any_inertial = false;
    double mass_kg = 0;
    std::vector<int> stack = {joint.child};
    while (!stack.empty()) {
      const int index = stack.back();
      stack.pop_back();
      const LinkDescription& link = robot.links[index];
      any_inertial |= link.has_inertial;
      mass_kg += link.has_inertial ? link.inertial.mass_kg : 0;
      stack.insert(stack.end(), fixed_children[index].begin(), fixed_children[index].end());
    }
    const std::string& name = robot.links[joint.child].name;
    if (!any_inertial) {
      fail(origin,
           fmt::format("link '{}', moved by joint '{}', has no <inertial> (nor any link fixed "
                       "to it)",
                       name, joint.name),
           "an <inertial> with mass > 0 on every link a moving joint carries");
    }
    if (!(mass_kg > 0)) {
      fail(origin,
           fmt::format("link '{}', moved by joint '{}', has total mass {} kg (with the links "
                       "fixed to it)",
                       name, joint.name, mass_kg),
           "mass > 0 on every body a moving joint carries");
    }
  }
}

RobotDescription convert_model(const urdf::ModelInterface& model, const XmlOutline& outline,
                               std::string_view origin) {
  RobotDescription robot;
  robot.name = model.getName();
  std::map<std::string, int> link_index;
  for (const std::string& name : outline.links) {
    link_index.emplace(name, static_cast<int>(robot.links.size()));
    robot.links.push_back(convert_link(*model.links_.at(name), outline, origin));
  }
  for (const std::string& name : outline.joints) {
    robot.joints.push_back(convert_joint(*model.joints_.at(name), link_index, origin));
  }
  robot.root = link_index.at(model.getRoot()->name);
  check_connected(robot, origin);
  check_moving_bodies_have_mass(robot, origin);
  return robot;
}

}  // namespace

RobotDescription parse_urdf(std::string_view xml, std::string_view origin) {
  const XmlOutline outline = outline_xml(xml, origin);
  const urdf::ModelInterfaceSharedPtr model = parse_with_urdfdom(outline.urdfdom_text, origin);
  return convert_model(*model, outline, origin);
}

RobotDescription load_urdf(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw core::InvalidInput("urdf", file.string(), "an existing, readable URDF file");
  }
  errno = 0;
  std::ifstream in(file);
  if (!in) {
    // It exists, so the open failed on permissions (or an I/O error): say so, with the reason.
    const int error = errno;
    throw core::InvalidInput("urdf", file.string(),
                             fmt::format("a readable URDF file (this one cannot be read: {})",
                                         error != 0 ? std::strerror(error) : "the open failed"));
  }
  std::ostringstream text;
  text << in.rdbuf();
  RobotDescription robot = parse_urdf(text.str(), file.string());
  robot.source = file;
  return robot;
}

}  // namespace odilab::plants
