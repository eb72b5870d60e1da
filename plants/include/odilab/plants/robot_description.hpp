#pragma once

/// @file
/// A robot as read from a URDF file, and the same robot as a tree of rigid bodies with the
/// fixed joints merged away: what the Simbody builder (and any other dynamics engine) needs.
///
/// URDF conventions kept: a joint's origin places the joint frame in the parent link's frame;
/// the joint axis is expressed in the joint frame; at zero joint position the child link's
/// frame is the joint frame. A link's inertial origin places its centre of mass (and the axes
/// of its inertia tensor) in the link frame. Units: m, kg, kg m^2, rad.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "odilab/core/robot_model.hpp"

namespace odilab::plants {

/// Mass properties of one link (or merged body).
struct Inertial {
  double mass_kg = 0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();  ///< centre of mass in the link frame
  /// Inertia about the centre of mass, in link-frame axes (the URDF's inertial rotation
  /// applied: I_link = R I_urdf R').
  Eigen::Matrix3d inertia_kgm2 = Eigen::Matrix3d::Zero();
};

/// A URDF <link>.
struct LinkDescription {
  std::string name;
  bool has_inertial = false;
  Inertial inertial;
  /// Collision shapes with `link` set and `placement` in this link's frame (`frame` unset).
  std::vector<core::CollisionShape> collisions;
};

/// URDF joint types accepted (planar and floating joints inside the tree are rejected).
enum class JointKind { kRevolute, kContinuous, kPrismatic, kFixed };

/// A URDF <joint>.
struct JointDescription {
  std::string name;
  JointKind kind = JointKind::kFixed;
  int parent = -1;                                           ///< index into RobotDescription::links
  int child = -1;                                            ///< index into RobotDescription::links
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< joint frame in parent frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();           ///< unit, in the joint frame
  bool has_position_limits = false;
  double lower = 0, upper = 0;  ///< [rad or m] when has_position_limits
  double velocity_limit = 0;    ///< [rad/s or m/s]; +inf when the file gives none
  double effort_limit = 0;      ///< [N m or N]; +inf when the file gives none
  double damping = 0;           ///< <dynamics damping>
  double friction = 0;          ///< <dynamics friction>
};

/// A whole URDF file: links and joints in file order, the root link, the file it came from.
struct RobotDescription {
  std::string name;
  std::vector<LinkDescription> links;
  std::vector<JointDescription> joints;
  int root = -1;                 ///< index of the root link
  std::filesystem::path source;  ///< the file read (empty when parsed from a string)
};

/// The most links a URDF may have (the largest robot models have a few hundred; the limit
/// bounds the time and memory a hostile file can take).
inline constexpr int kMaxUrdfLinks = 10000;

/// Reads and validates a URDF file. Throws core::InvalidInput naming the file (parameter
/// "urdf") and the offending link or joint on: missing or unreadable file, XML or URDF parse
/// error, unknown or unsupported joint type, zero-length axis, missing <inertial> on a link
/// that a moving joint carries (merged fixed children count), non-positive mass or an inertia
/// that is not symmetric positive semi-definite with the triangle inequalities, negative
/// limits (velocity, effort, damping, friction), lower > upper, closed kinematic loops, more
/// than one root, more than kMaxUrdfLinks links.
///
/// Where the URDF specification is silent or lenient:
/// * Capsules: `<capsule radius length>` (the ROS 2 proposal) and `<drake:capsule radius length>`
///   (Drake) are accepted in <collision> (and ignored in <visual>); urdfdom 3.0 does not know
///   them. Cylinders need radius > 0 and length > 0, capsules radius > 0 and length >= 0.
/// * A <limit> velocity or effort of 0 means "not given" and becomes +inf; urdfdom requires the
///   attributes on revolute and prismatic joints. A missing lower or upper is 0 (the spec).
/// * Continuous joints have no position limits, whatever their <limit> says.
/// * A missing <axis> is (1, 0, 0) (the spec); any axis is normalised, a zero one rejected.
/// * A link's mass may be 0 (sensor frames), but every body a moving joint carries, with the
///   links fixed to it, needs an <inertial> and a total mass > 0. Inertia checks allow a
///   relative tolerance of 1e-9 of the trace.
/// * Everything urdfdom reports as an error is fatal (urdfdom itself sometimes drops the element
///   and carries on); its console output is captured, so only the exception's one line remains.
///   The capture swaps console_bridge's process-wide output handler for the duration of the
///   parse (serialised by a mutex): log lines other code sends through console_bridge meanwhile
///   are dropped.
/// * Elements urdfdom ignores (<transmission>, <gazebo>, <sensor>, Drake's extensions) are
///   ignored here too; <visual> is not kept.
RobotDescription load_urdf(const std::filesystem::path& file);

/// The same from XML text; `origin` names the source in error messages.
RobotDescription parse_urdf(std::string_view xml, std::string_view origin = "<string>");

/// One rigid body of the merged tree.
struct TreeBody {
  std::string name;  ///< the URDF link that heads it (the child of its moving joint)
  int parent = -1;   ///< index of the parent body; -1: the ground (or the floating base's world)
  /// The joint that moves this body relative to its parent. For the root body: kFixed (welded
  /// to the world at `origin`) or floating (see KinematicTree::floating_base).
  JointKind kind = JointKind::kFixed;
  std::string joint_name;  ///< URDF name of that joint (empty for the root)
  /// Joint frame in the parent body's frame (fixed links between them folded in).
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< unit, in the joint frame
  core::JointInfo joint;  ///< limits, damping, friction; q_index/v_index in the tree's order
  Inertial inertial;      ///< merged mass properties, in this body's frame
};

/// A named frame (every URDF link) rigidly attached to a body.
struct TreeFrame {
  std::string name;
  int body = -1;  ///< index into KinematicTree::bodies
  Eigen::Isometry3d placement = Eigen::Isometry3d::Identity();  ///< frame in the body frame
};

/// The robot as a tree of rigid bodies, parents before children, fixed joints merged: each
/// fixed child's mass properties added to its moving ancestor (parallel-axis theorem) and its
/// frame kept in `frames`; its collision shapes moved to the body with their placement.
struct KinematicTree {
  std::string name;
  bool floating_base = false;
  std::vector<TreeBody> bodies;
  std::vector<TreeFrame> frames;  ///< one per URDF link, in URDF link order
  /// Collision shapes; `frame` indexes `frames`, `placement` is in that frame.
  std::vector<core::CollisionShape> collisions;
  int nq = 0, nv = 0;  ///< 7 + joints and 6 + joints for a floating base
};

/// Builds the merged tree. With `floating_base`, the root body gets a free joint (7 q, 6 v);
/// otherwise it is welded to the world at the identity. Bodies are numbered depth-first from
/// the root (body 0), children in the file order of their joints, so the joints of one limb are
/// contiguous in q and v; the root body's `joint` is unused. A body's frame is the frame of the
/// link that heads it; a link fixed to it sits at TreeFrame::placement, and the body's mass
/// properties are the sum of its links' (parallel-axis theorem about the merged centre of mass).
/// Throws core::InvalidInput when a moving body (or the floating root) ends with zero mass or a
/// singular inertia that its joint needs.
KinematicTree make_kinematic_tree(const RobotDescription& description, bool floating_base);

/// Parameters changed relative to the file, for model-mismatch studies.
struct ModelPerturbation {
  double mass_scale = 1;     ///< > 0: every body's mass and inertia multiplied by it
  double inertia_scale = 1;  ///< > 0: every body's inertia multiplied by it, on top
  Eigen::Vector3d com_offset_m = Eigen::Vector3d::Zero();  ///< added to every body's CoM
};

/// The tree with every moving body's mass properties perturbed (the root of a fixed-base robot,
/// welded to the world, too). Throws core::InvalidInput naming "mass_scale", "inertia_scale" or
/// "com_offset" when a scale is not finite and > 0 or an offset not finite.
KinematicTree perturbed(const KinematicTree& tree, const ModelPerturbation& perturbation);

}  // namespace odilab::plants
