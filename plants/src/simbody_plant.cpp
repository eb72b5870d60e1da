// MultibodyPlant: the Simbody system of a robot with the actuator layer (servo, joint damping
// and friction) and the feet contacts, integrated by core's SUNDIALS wrapper or, as the
// reference, by Simbody's Runge-Kutta-Merson integrator.

#include <fmt/format.h>

#include <Simbody.h>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "odilab/core/error.hpp"
#include "odilab/core/integrator.hpp"
#include "odilab/plants/multibody_plant.hpp"
#include "odilab/plants/servo_reference.hpp"
#include "odilab/plants/tree_kinematics.hpp"
#include "simbody_system.hpp"
#include "simbody_unilateral_contact.hpp"

namespace odilab::plants {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// ---- Parameter checks -----------------------------------------------------------------------

/// One value for every joint (size 1) or one per joint; each checked by `check`.
template <typename Check>
Eigen::VectorXd per_joint(const char* parameter, const Eigen::VectorXd& values, int joints,
                          Check check) {
  if (values.size() != 1 && values.size() != joints) {
    throw core::InvalidInput(parameter, fmt::format("a vector of size {}", values.size()),
                             fmt::format("size 1 (every joint) or {} (one per joint)", joints));
  }
  for (Eigen::Index j = 0; j < values.size(); ++j) {
    check(parameter, values(j));
  }
  if (values.size() == 1) {
    return Eigen::VectorXd::Constant(joints, values(0));
  }
  return values;
}

void require_gain(const char* parameter, double value) {
  core::require_in_range(parameter, value, 0.0, kInfinity);
}

void require_effort_limit(const char* parameter, double value) {
  if (!(value >= 0.0)) {  // NaN fails too; +inf is allowed
    throw core::InvalidInput(parameter, core::format_number(value),
                             "an effort >= 0 (+inf: no saturation)");
  }
}

void require_valid(const PlantOptions& o) {
  core::require_positive("dt", o.dt_s);
  core::require_positive("rtol", o.rtol);
  core::require_positive("atol", o.atol);
  core::require_in_range("max_step", o.max_step_s, 0.0, kInfinity,
                         "max_step >= 0 [s] (0: no limit)");
  core::require_in_range("initial_step", o.initial_step_s, 0.0, kInfinity,
                         "initial_step >= 0 [s] (0: the solver's estimate)");
  core::require_positive("constraint_tolerance", o.constraint_tolerance);
  core::require_positive("friction_velocity", o.friction_velocity);
  const ContactParameters& c = o.contacts;
  if (o.ankle.enabled) {
    core::require_positive("ankle.stiffness", o.ankle.stiffness_nm_per_rad);
    core::require_in_range("ankle.damping", o.ankle.damping_nms_per_rad, 0.0, kInfinity);
    core::require_positive("ankle.sole_mass", o.ankle.sole_mass_kg);
    core::require_positive("ankle.sole_gyration_radius", o.ankle.sole_gyration_radius_m);
    if (c.model == ContactModel::kNone || c.feet.empty()) {
      throw core::InvalidInput("ankle", "ankle flexibility without feet contacts",
                               "contacts weld, compliant or unilateral with at least one foot");
    }
  }
  if (c.model == ContactModel::kNone) {
    return;
  }
  if (c.feet.empty()) {
    throw core::InvalidInput("contacts.feet", "an empty list",
                             "at least one foot frame with a contact model");
  }
  if (c.model == ContactModel::kCompliant) {
    core::require_positive("contacts.stiffness", c.stiffness_n_per_m);
    core::require_in_range("contacts.damping", c.damping_ns_per_m, 0.0, kInfinity);
    core::require_positive("contacts.rotational_stiffness", c.rotational_stiffness_nm_per_rad);
    core::require_in_range("contacts.rotational_damping", c.rotational_damping_nms_per_rad, 0.0,
                           kInfinity);
  }
  if (c.model == ContactModel::kUnilateral) {
    validate_unilateral_contact(c.unilateral, c.feet.size());
  }
}

/// Throws InvalidInput(parameter) unless `x` has `size` finite entries.
void require_vector(const char* parameter, const Eigen::Ref<const Eigen::VectorXd>& x,
                    Eigen::Index size) {
  if (x.size() != size) {
    throw core::InvalidInput(parameter, fmt::format("a vector of size {}", x.size()),
                             fmt::format("size {}", size));
  }
  for (Eigen::Index i = 0; i < size; ++i) {
    if (!std::isfinite(x(i))) {
      throw core::InvalidInput(parameter, fmt::format("entry {} = {}", i, x(i)), "finite entries");
    }
  }
}

core::IntegratorMethod sundials_method(PlantIntegrator integrator) {
  switch (integrator) {
    case PlantIntegrator::kCvodeAdams:
      return core::IntegratorMethod::CvodeAdams;
    case PlantIntegrator::kCvodeBdf:
      return core::IntegratorMethod::CvodeBdf;
    case PlantIntegrator::kArkodeDirk:
      return core::IntegratorMethod::ArkodeDirk;
    case PlantIntegrator::kArkodeErk:
    case PlantIntegrator::kSimbodyRungeKuttaMerson:
      break;
  }
  return core::IntegratorMethod::ArkodeErk;
}

// ---- Conversions ----------------------------------------------------------------------------

Eigen::Isometry3d to_eigen(const SimTK::Transform& X) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      out.linear()(i, j) = X.R()[i][j];
    }
    out.translation()(i) = X.p()[i];
  }
  return out;
}

Eigen::Vector3d to_eigen(const SimTK::Vec3& v) {
  return {v[0], v[1], v[2]};
}

SimTK::Vec3 to_vec3(const Eigen::Vector3d& v) {
  return {v(0), v(1), v(2)};
}

core::Vector6d to_wrench(const SimTK::Vec3& torque, const SimTK::Vec3& force) {
  core::Vector6d w;
  w << torque[0], torque[1], torque[2], force[0], force[1], force[2];
  return w;
}

// ---- The actuator layer and the compliant feet, as one Simbody force ------------------------

/// A foot frame F on body B held at the anchor pose A by the compliant contact.
struct CompliantFoot {
  SimTK::MobilizedBodyIndex body;
  SimTK::Transform X_BF;
  SimTK::Transform X_GA;  // the anchor: the foot's pose at reset
};

/// Everything the force needs, owned by the plant; the force only reads it.
struct Actuation {
  ServoMode mode = ServoMode::kTorque;
  bool track_velocity = true;
  ReferenceInterpolation interpolation = ReferenceInterpolation::kCubic;
  std::vector<int> q_index, v_index;  // per joint, into Simbody's q and u (followers included)
  Eigen::VectorXd kp, kd, effort_limit, damping, friction;
  // Mimic followers: not actuated, but their own URDF damping and friction act on them.
  std::vector<int> follower_v_index;
  Eigen::VectorXd follower_damping, follower_friction;
  double friction_velocity = 0.01;
  Eigen::VectorXd held_tau, held_q, held_v;  // the command of the tick (q*, v* at its end)
  Eigen::VectorXd start_q, start_v;          // kCubic: the reference at the tick's start
  double tick_start = 0;                     // t_k [s]
  double dt = 0.005;                         // [s]
  ContactParameters contact;
  std::vector<CompliantFoot> feet;

  /// The position reference (q*_j(t), v*_j(t)) of the header's equations.
  ReferencePoint reference(Eigen::Index j, double t) const {
    if (interpolation == ReferenceInterpolation::kHold) {
      return {held_q(j), held_v(j)};
    }
    return hermite_reference(start_q(j), start_v(j), held_q(j), held_v(j), dt, t - tick_start);
  }

  /// tau_act_j at time t, joint position qj and velocity vj (see the header's equations).
  double effort(Eigen::Index j, double qj, double vj, double t) const {
    double tau = held_tau(j);
    if (mode == ServoMode::kPosition) {
      const ReferencePoint r = reference(j, t);
      const double v_star = track_velocity ? r.v : 0.0;
      tau = kp(j) * (r.q - qj) + kd(j) * (v_star - vj);
    }
    return std::clamp(tau, -effort_limit(j), effort_limit(j));
  }

  /// tau_passive_j: viscous damping and tanh-smoothed Coulomb friction.
  double passive(Eigen::Index j, double vj) const {
    return -damping(j) * vj - friction(j) * std::tanh(vj / friction_velocity);
  }
  /// The same on mimic follower f.
  double follower_passive(Eigen::Index f, double vf) const {
    return -follower_damping(f) * vf - follower_friction(f) * std::tanh(vf / friction_velocity);
  }
};

/// The compliant contact's wrench on the foot at F in Ground, [torque; force].
SimTK::SpatialVec compliant_wrench(const Actuation& a, const CompliantFoot& foot,
                                   const SimTK::MobilizedBody& body, const SimTK::State& s) {
  const SimTK::Transform& X_GB = body.getBodyTransform(s);
  const SimTK::Transform X_GF = X_GB * foot.X_BF;
  const SimTK::Vec3 r_BF = X_GB.R() * foot.X_BF.p();
  const SimTK::SpatialVec& V_GB = body.getBodyVelocity(s);
  const SimTK::Vec3 v_F = V_GB[1] + V_GB[0] % r_BF;
  const SimTK::Vec4 angle_axis = (X_GF.R() * ~foot.X_GA.R()).convertRotationToAngleAxis();
  const SimTK::Vec3 rotation =
      angle_axis[0] * SimTK::Vec3(angle_axis[1], angle_axis[2], angle_axis[3]);
  const ContactParameters& c = a.contact;
  const SimTK::Vec3 force =
      -c.stiffness_n_per_m * (X_GF.p() - foot.X_GA.p()) - c.damping_ns_per_m * v_F;
  const SimTK::Vec3 torque =
      -c.rotational_stiffness_nm_per_rad * rotation - c.rotational_damping_nms_per_rad * V_GB[0];
  return {torque, force};
}

/// Spring energy of a compliant foot, k |p_F - p_A|^2 / 2 + k_r theta^2 / 2.
double compliant_energy(const Actuation& a, const CompliantFoot& foot,
                        const SimTK::MobilizedBody& body, const SimTK::State& s) {
  const SimTK::Transform X_GF = body.getBodyTransform(s) * foot.X_BF;
  const double theta = (X_GF.R() * ~foot.X_GA.R()).convertRotationToAngleAxis()[0];
  const double e2 = (X_GF.p() - foot.X_GA.p()).normSqr();
  return 0.5 * a.contact.stiffness_n_per_m * e2 +
         0.5 * a.contact.rotational_stiffness_nm_per_rad * theta * theta;
}

class PlantForce : public SimTK::Force::Custom::Implementation {
 public:
  PlantForce(const SimTK::SimbodyMatterSubsystem& matter, const Actuation& actuation)
      : matter_(matter), a_(actuation) {}

  void calcForce(const SimTK::State& s, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>& /*particle_forces*/,
                 SimTK::Vector& mobility_forces) const override {
    const SimTK::Vector& q = s.getQ();
    const SimTK::Vector& u = s.getU();
    for (Eigen::Index j = 0; j < a_.kp.size(); ++j) {
      const int qi = a_.q_index[std::size_t(j)];
      const int vi = a_.v_index[std::size_t(j)];
      mobility_forces[vi] += a_.effort(j, q[qi], u[vi], s.getTime()) + a_.passive(j, u[vi]);
    }
    for (Eigen::Index f = 0; f < a_.follower_damping.size(); ++f) {
      const int vi = a_.follower_v_index[std::size_t(f)];
      mobility_forces[vi] += a_.follower_passive(f, u[vi]);
    }
    for (const CompliantFoot& foot : a_.feet) {
      const SimTK::MobilizedBody& body = matter_.getMobilizedBody(foot.body);
      const SimTK::SpatialVec w = compliant_wrench(a_, foot, body, s);
      const SimTK::Vec3 r_BF = body.getBodyTransform(s).R() * foot.X_BF.p();
      body_forces[foot.body] += SimTK::SpatialVec(w[0] + r_BF % w[1], w[1]);
    }
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override {
    double energy = 0.0;
    for (const CompliantFoot& foot : a_.feet) {
      energy += compliant_energy(a_, foot, matter_.getMobilizedBody(foot.body), s);
    }
    return energy;
  }

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
  const Actuation& a_;
};

/// True when `I` is a physical rotational inertia: symmetric positive definite and its principal
/// moments obey the triangle inequality.
bool physical_inertia(const Eigen::Matrix3d& I) {
  const Eigen::Vector3d m = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
  return m(0) > 0 && m(0) + m(1) >= m(2) * (1 - 1e-12);
}

/// Splits the body of foot frame F (at X_BF on body B) into B, which keeps the rest of its mass,
/// and a sole body S, joined at F by the bushing of AnkleFlexibility; returns S. Both parts keep
/// the link's centre of mass c, the sole with the central inertia m_s r^2 1, the rest with the
/// link's central inertia less that: together they are the link at zero deflection.
SimTK::MobilizedBody::Gimbal add_sole(detail::SimbodySystem& sys, SimTK::MobilizedBodyIndex body,
                                      const SimTK::Transform& X_BF, const AnkleFlexibility& a,
                                      const std::string& foot) {
  SimTK::MobilizedBody& ankle = sys.matter.updMobilizedBody(body);
  const SimTK::MassProperties link = ankle.getDefaultMassProperties();
  const double m_s = a.sole_mass_kg;
  const double j_s = m_s * a.sole_gyration_radius_m * a.sole_gyration_radius_m;
  const double m_a = link.getMass() - m_s;
  const SimTK::Vec3& c = link.getMassCenter();
  const SimTK::Mat33 central = link.calcCentralInertia().toMat33();
  Eigen::Matrix3d I_rest;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      I_rest(i, j) = central[i][j] - (i == j ? j_s : 0.0);
    }
  }
  if (!(m_a > 0) || !physical_inertia(I_rest)) {
    throw core::InvalidInput(
        "ankle.sole_mass", core::format_number(m_s),
        fmt::format("a sole lighter than foot {}'s link ({} kg) and whose m_s r^2 the link's "
                    "central inertia can spare (the rest must stay a physical inertia)",
                    foot, core::format_number(link.getMass())));
  }
  SimTK::Mat33 rest_central;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      rest_central[i][j] = I_rest(i, j);
    }
  }
  // Simbody's MassProperties take the inertia about the body origin: central + parallel axes.
  ankle.setDefaultMassProperties(
      SimTK::MassProperties(m_a, c, SimTK::Inertia(rest_central) + SimTK::Inertia(c, m_a)));
  const SimTK::Vec3 c_S = ~X_BF * c;  // the centre of mass in the sole's frame (F at rest)
  const SimTK::Body::Rigid sole_body(
      SimTK::MassProperties(m_s, c_S, SimTK::Inertia(j_s) + SimTK::Inertia(c_S, m_s)));
  SimTK::MobilizedBody::Gimbal sole(ankle, X_BF, sole_body, SimTK::Transform());
  sys.extra_q += 3;
  sys.extra_u += 3;
  for (int i = 0; i < 3; ++i) {
    // The force subsystem owns the elements; the handles are not needed afterwards.
    // NOLINTNEXTLINE(bugprone-unused-raii): the temporary handle is the intended use
    SimTK::Force::MobilityLinearSpring(sys.forces, sole, SimTK::MobilizerQIndex(i),
                                       a.stiffness_nm_per_rad, 0.0);
    // NOLINTNEXTLINE(bugprone-unused-raii): the temporary handle is the intended use
    SimTK::Force::MobilityLinearDamper(sys.forces, sole, SimTK::MobilizerUIndex(i),
                                       a.damping_nms_per_rad);
  }
  return sole;
}

/// The joints with a coordinate (mimic followers excluded), in coordinate order.
std::vector<core::JointInfo> moving_joints(const KinematicTree& tree) {
  std::vector<core::JointInfo> joints;
  for (const TreeBody& body : tree.bodies) {
    if (body.kind != JointKind::kFixed && body.parent >= 0 && !body.is_mimic_follower()) {
      joints.push_back(body.joint);
    }
  }
  std::sort(joints.begin(), joints.end(), [](const core::JointInfo& a, const core::JointInfo& b) {
    return a.v_index < b.v_index;
  });
  return joints;
}

}  // namespace

std::string_view to_string(ReferenceInterpolation interpolation) {
  return interpolation == ReferenceInterpolation::kHold ? "hold" : "cubic";
}

ReferenceInterpolation parse_reference_interpolation(std::string_view text,
                                                     const std::string& parameter) {
  for (const auto interpolation : {ReferenceInterpolation::kHold, ReferenceInterpolation::kCubic}) {
    if (text == to_string(interpolation)) {
      return interpolation;
    }
  }
  throw core::InvalidInput(parameter, std::string(text), "hold or cubic");
}

std::string_view to_string(ContactModel model) {
  switch (model) {
    case ContactModel::kNone:
      return "none";
    case ContactModel::kWeld:
      return "weld";
    case ContactModel::kCompliant:
      return "compliant";
    case ContactModel::kUnilateral:
      return "unilateral";
  }
  return "unknown";
}

ContactModel parse_contact_model(std::string_view text, const std::string& parameter) {
  for (const auto model : {ContactModel::kNone, ContactModel::kWeld, ContactModel::kCompliant,
                           ContactModel::kUnilateral}) {
    if (text == to_string(model)) {
      return model;
    }
  }
  throw core::InvalidInput(parameter, std::string(text), "none, weld, compliant or unilateral");
}

std::string_view to_string(PlantIntegrator integrator) {
  switch (integrator) {
    case PlantIntegrator::kCvodeAdams:
      return "cvode-adams";
    case PlantIntegrator::kCvodeBdf:
      return "cvode-bdf";
    case PlantIntegrator::kArkodeErk:
      return "arkode-erk";
    case PlantIntegrator::kArkodeDirk:
      return "arkode-dirk";
    case PlantIntegrator::kSimbodyRungeKuttaMerson:
      return "simbody-rkm";
  }
  return "unknown";
}

PlantIntegrator parse_plant_integrator(std::string_view text, const std::string& parameter) {
  for (const auto integrator :
       {PlantIntegrator::kCvodeAdams, PlantIntegrator::kCvodeBdf, PlantIntegrator::kArkodeErk,
        PlantIntegrator::kArkodeDirk, PlantIntegrator::kSimbodyRungeKuttaMerson}) {
    if (text == to_string(integrator)) {
      return integrator;
    }
  }
  throw core::InvalidInput(parameter, std::string(text),
                           "cvode-adams, cvode-bdf, arkode-erk, arkode-dirk or simbody-rkm");
}

// ---- The plant ------------------------------------------------------------------------------

struct MultibodyPlant::Impl {
  Impl(const KinematicTree& tree, const PlantOptions& o);

  int joint_count() const { return static_cast<int>(joints.size()); }
  bool needs_projection() const {
    return sys->tree.floating_base || !welds.empty() || !sys->tree.mimic_joints.empty();
  }
  /// The right-hand side is continuous at t_k (the cubic position reference) and the
  /// integrator stands at the plant's state, or within atol of it (the last projection onto the
  /// constraints moved no entry of the state by more than atol, the integrator's own absolute
  /// accuracy): a SUNDIALS integrator may continue, keeping its order, step and Jacobian.
  bool may_continue() const {
    return primed && actuation.mode == ServoMode::kPosition &&
           actuation.interpolation == ReferenceInterpolation::kCubic && !projection_moved;
  }
  void hold_command_of_tick();

  void set_up_actuation();
  void set_up_contacts();
  void set_up_integrator();

  void anchor_welds(const Eigen::VectorXd& q);
  void set_state(const Eigen::VectorXd& q, const Eigen::Ref<const Eigen::VectorXd>& v, double t);
  void anchor_compliant_feet();
  void hold_current_state();
  void refresh_outputs();

  StepStatus advance();
  StepStatus advance_sundials(double t_next);
  StepStatus advance_rkm(double t_next);
  int rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> xdot);

  SimTK::Transform frame_transform(int frame) const;
  const SimTK::MobilizedBody& foot_body(int i) const;

  PlantOptions options;
  std::unique_ptr<detail::SimbodySystem> sys;
  std::vector<core::JointInfo> joints;
  Actuation actuation;
  std::vector<int> foot_frames;
  std::vector<SimTK::Constraint::Weld> welds;
  std::optional<detail::UnilateralFeet> unilateral;

  SimTK::State state;  // the current state; also the scratch state of the right-hand side
  std::optional<core::Integrator> integrator;
  std::unique_ptr<SimTK::RungeKuttaMersonIntegrator> rkm;
  double rkm_next_step = 0;        // RKM's predicted step size, carried over the restarts
  bool primed = false;             // the SUNDIALS integrator's state is the plant's, at t_k
  bool projection_moved = false;   // the last tick's projection moved the state by > atol
  bool reference_started = false;  // a tick has run since reset(): start_q/v hold its end
  Eigen::VectorXd y;               // [q; u; z] at the start of a tick

  double t0 = 0;
  long tick = 0;
  Eigen::VectorXd q, v;
  PlantCounters last, total;
  std::string message;
};

MultibodyPlant::Impl::Impl(const KinematicTree& tree, const PlantOptions& o)
    : options((require_valid(o), o)), sys(detail::build_simbody_system(tree)) {
  joints = moving_joints(sys->tree);
  set_up_actuation();
  set_up_contacts();
  // The force subsystem adopts the implementation; the handle is not needed afterwards.
  // NOLINTNEXTLINE(bugprone-unused-raii): the temporary handle is the intended use
  SimTK::Force::Custom(sys->forces, new PlantForce(sys->matter, actuation));
  sys->finalize();
  state = sys->state;
  set_up_integrator();
  const Eigen::VectorXd q_neutral = [&] {
    Eigen::VectorXd neutral = Eigen::VectorXd::Zero(sys->tree.nq);
    if (sys->tree.floating_base) {
      neutral(0) = 1.0;
    }
    return neutral;
  }();
  set_state(q_neutral, Eigen::VectorXd::Zero(sys->tree.nv), 0.0);
}

void MultibodyPlant::Impl::set_up_actuation() {
  const int n = joint_count();
  const ServoParameters& servo = options.servo;
  Actuation& a = actuation;
  a.mode = servo.mode;
  a.track_velocity = servo.track_velocity;
  a.interpolation = servo.interpolation;
  a.dt = options.dt_s;
  a.kp = per_joint("servo.kp", servo.kp, n, require_gain);
  a.kd = per_joint("servo.kd", servo.kd, n, require_gain);
  a.damping.resize(n);
  a.friction.resize(n);
  a.effort_limit.resize(n);
  // Simbody's indices of each joint (the model's coordinates skip the mimic followers).
  std::vector<int> full_q(std::size_t(sys->tree.nq), -1), full_v(std::size_t(sys->tree.nv), -1);
  for (const TreeBody& body : sys->tree.bodies) {
    if (body.parent >= 0 && !body.is_mimic_follower()) {
      full_q[std::size_t(body.joint.q_index)] = body.full_q_index;
      full_v[std::size_t(body.joint.v_index)] = body.full_v_index;
    }
  }
  for (int j = 0; j < n; ++j) {
    const core::JointInfo& joint = joints[std::size_t(j)];
    a.q_index.push_back(full_q[std::size_t(joint.q_index)]);
    a.v_index.push_back(full_v[std::size_t(joint.v_index)]);
    a.damping(j) = options.use_joint_damping ? joint.damping : 0.0;
    a.friction(j) = options.use_joint_friction ? joint.friction : 0.0;
    a.effort_limit(j) = joint.effort_limit;
  }
  std::vector<double> follower_damping, follower_friction;
  for (const TreeBody& body : sys->tree.bodies) {
    if (body.is_mimic_follower()) {
      a.follower_v_index.push_back(body.full_v_index);
      follower_damping.push_back(options.use_joint_damping ? body.joint.damping : 0.0);
      follower_friction.push_back(options.use_joint_friction ? body.joint.friction : 0.0);
    }
  }
  a.follower_damping = Eigen::Map<const Eigen::VectorXd>(
      follower_damping.data(), static_cast<Eigen::Index>(follower_damping.size()));
  a.follower_friction = Eigen::Map<const Eigen::VectorXd>(
      follower_friction.data(), static_cast<Eigen::Index>(follower_friction.size()));
  if (servo.effort_limit.size() > 0) {
    a.effort_limit = per_joint("servo.effort_limit", servo.effort_limit, n, require_effort_limit);
  }
  a.friction_velocity = options.friction_velocity;
  a.held_tau.setZero(n);
  a.held_q.setZero(n);
  a.held_v.setZero(n);
  a.start_q.setZero(n);
  a.start_v.setZero(n);
  a.contact = options.contacts;
}

void MultibodyPlant::Impl::set_up_contacts() {
  const ContactParameters& c = options.contacts;
  if (c.model == ContactModel::kNone) {
    return;
  }
  for (const std::string& name : c.feet) {
    const auto& frames = sys->tree.frames;
    const auto it = std::find_if(frames.begin(), frames.end(),
                                 [&](const TreeFrame& f) { return f.name == name; });
    if (it == frames.end()) {
      throw core::InvalidInput("contacts.feet", name, "frames of the robot (URDF link names)");
    }
    const int frame = static_cast<int>(it - frames.begin());
    foot_frames.push_back(frame);
    if (options.ankle.enabled) {
      // The foot frame now stands for the sole, below the bushing.
      const SimTK::MobilizedBody::Gimbal sole =
          add_sole(*sys, sys->frame_body[std::size_t(frame)],
                   sys->frame_placement[std::size_t(frame)], options.ankle, name);
      sys->frame_body[std::size_t(frame)] = sole.getMobilizedBodyIndex();
      sys->frame_placement[std::size_t(frame)] = SimTK::Transform();
    }
    const SimTK::MobilizedBodyIndex body = sys->frame_body[std::size_t(frame)];
    const SimTK::Transform& X_BF = sys->frame_placement[std::size_t(frame)];
    if (c.model == ContactModel::kWeld) {
      welds.emplace_back(sys->matter.updGround(), SimTK::Transform(),
                         sys->matter.updMobilizedBody(body), X_BF);
    } else if (c.model == ContactModel::kCompliant) {
      actuation.feet.push_back({body, X_BF, SimTK::Transform()});
    }
  }
  if (c.model == ContactModel::kUnilateral) {
    unilateral.emplace(*sys, foot_frames, c.unilateral);
  }
}

void MultibodyPlant::Impl::set_up_integrator() {
  y.resize(state.getNY());
  if (options.integrator == PlantIntegrator::kSimbodyRungeKuttaMerson) {
    rkm = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(sys->system);
    rkm->setAccuracy(options.rtol);
    rkm->setConstraintTolerance(options.constraint_tolerance);
    rkm->setAllowInterpolation(false);
    return;
  }
  core::IntegratorSettings settings;
  settings.method = sundials_method(options.integrator);
  settings.rtol = options.rtol;
  settings.atol = options.atol;
  settings.max_step = options.max_step_s;
  settings.initial_step = options.initial_step_s;
  integrator.emplace(
      y.size(),
      [this](double t, const Eigen::Ref<const Eigen::VectorXd>& x,
             Eigen::Ref<Eigen::VectorXd> xdot) { return rhs(t, x, xdot); },
      settings);
}

int MultibodyPlant::Impl::rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                              Eigen::Ref<Eigen::VectorXd> xdot) {
  SimTK::Vector& state_y = state.updY();
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    state_y[int(i)] = x(i);
  }
  state.setTime(t);
  sys->system.realize(state, SimTK::Stage::Acceleration);
  const SimTK::Vector& ydot = state.getYDot();
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    xdot(i) = ydot[int(i)];
  }
  return 0;
}

SimTK::Transform MultibodyPlant::Impl::frame_transform(int frame) const {
  const std::size_t f = std::size_t(frame);
  return sys->matter.getMobilizedBody(sys->frame_body[f]).getBodyTransform(state) *
         sys->frame_placement[f];
}

const SimTK::MobilizedBody& MultibodyPlant::Impl::foot_body(int i) const {
  return sys->matter.getMobilizedBody(sys->frame_body[std::size_t(foot_frames[std::size_t(i)])]);
}

// Welds are topology: their ground-side frame is moved to the feet's poses at q and the
// topology realised again (a fresh default state).
void MultibodyPlant::Impl::anchor_welds(const Eigen::VectorXd& q_full) {
  for (int i = 0; i < q_full.size(); ++i) {
    state.updQ()[i] = q_full(i);
  }
  sys->system.realize(state, SimTK::Stage::Position);
  for (std::size_t i = 0; i < welds.size(); ++i) {
    welds[i].setDefaultFrameOnBody1(frame_transform(foot_frames[i]));
  }
  state = sys->system.realizeTopology();
  sys->system.realizeModel(state);
}

void MultibodyPlant::Impl::set_state(const Eigen::VectorXd& q_reset,
                                     const Eigen::Ref<const Eigen::VectorXd>& v_reset, double t) {
  // Every joint's coordinates, mimic followers at multiplier * leader + offset.
  const Eigen::VectorXd q_full = full_configuration(sys->tree, q_reset);
  const Eigen::VectorXd v_full = velocity_map(sys->tree) * v_reset;
  state.updQ() = 0;  // the ankle bushings (if any) start undeflected and at rest
  state.updU() = 0;
  if (!welds.empty()) {
    anchor_welds(q_full);
  }
  for (int i = 0; i < q_full.size(); ++i) {
    state.updQ()[i] = q_full(i);
  }
  for (int i = 0; i < v_full.size(); ++i) {
    state.updU()[i] = v_full(i);
  }
  state.setTime(t);
  if (needs_projection()) {
    sys->system.project(state, options.constraint_tolerance);
  }
  anchor_compliant_feet();
  t0 = t;
  tick = 0;
  last = {};
  total = {};
  message.clear();
  rkm_next_step = 0;
  primed = false;
  projection_moved = false;
  reference_started = false;
  refresh_outputs();
  hold_current_state();
}

void MultibodyPlant::Impl::anchor_compliant_feet() {
  sys->system.realize(state, SimTK::Stage::Position);
  for (CompliantFoot& foot : actuation.feet) {
    foot.X_GA = sys->matter.getMobilizedBody(foot.body).getBodyTransform(state) * foot.X_BF;
  }
}

void MultibodyPlant::Impl::hold_current_state() {
  actuation.held_tau.setZero();
  for (int j = 0; j < joint_count(); ++j) {
    actuation.held_q(j) = q(joints[std::size_t(j)].q_index);
    actuation.held_v(j) = v(joints[std::size_t(j)].v_index);
  }
  actuation.start_q = actuation.held_q;
  actuation.start_v = actuation.held_v;
  actuation.tick_start = t0;
}

// Called with the new command in held_q/held_v: the cubic reference of this tick starts where
// the last tick's ended (its command), or, on the first tick after reset(), at the command.
void MultibodyPlant::Impl::hold_command_of_tick() {
  Actuation& a = actuation;
  if (!reference_started) {
    a.start_q = a.held_q;
    a.start_v = a.held_v;
  }
  a.tick_start = t0 + static_cast<double>(tick) * options.dt_s;
  reference_started = true;
}

void MultibodyPlant::Impl::refresh_outputs() {
  const SimTK::Vector& state_q = state.getQ();
  const SimTK::Vector& state_u = state.getU();
  const KinematicTree& tree = sys->tree;
  q.resize(tree.nq);
  v.resize(tree.nv);
  const int base_q = tree.floating_base ? 7 : 0;
  const int base_v = tree.floating_base ? 6 : 0;
  for (int i = 0; i < base_q; ++i) {
    q(i) = state_q[i];
  }
  for (int i = 0; i < base_v; ++i) {
    v(i) = state_u[i];
  }
  for (const TreeBody& body : tree.bodies) {  // the model's coordinates: followers skipped
    if (body.parent >= 0 && !body.is_mimic_follower()) {
      q(body.joint.q_index) = state_q[body.full_q_index];
      v(body.joint.v_index) = state_u[body.full_v_index];
    }
  }
}

StepStatus MultibodyPlant::Impl::advance() {
  const double t_next = t0 + static_cast<double>(tick + 1) * options.dt_s;
  const StepStatus status = rkm ? advance_rkm(t_next) : advance_sundials(t_next);
  total.steps += last.steps;
  total.rhs_evals += last.rhs_evals;
  total.jacobian_evals += last.jacobian_evals;
  total.failed_steps += last.failed_steps;
  total.restarts += last.restarts;
  if (status != StepStatus::kOk) {
    reference_started = false;  // the next tick starts its reference at its command
    return status;
  }
  if (needs_projection()) {
    const SimTK::Vector& state_y = state.getY();
    for (int i = 0; i < state_y.size(); ++i) {
      y(i) = state_y[i];  // y is free until the next restart fills it
    }
    sys->system.project(state, options.constraint_tolerance);
    double moved = 0;
    for (int i = 0; i < state_y.size(); ++i) {
      moved = std::max(moved, std::abs(state_y[i] - y(i)));
    }
    projection_moved = moved > options.atol;
  }
  ++tick;
  message.clear();
  refresh_outputs();
  return status;
}

StepStatus MultibodyPlant::Impl::advance_sundials(double t_next) {
  const double t_start = state.getTime();
  last.restarts = may_continue() ? 0 : 1;
  if (last.restarts == 1) {
    const SimTK::Vector& state_y = state.getY();
    for (int i = 0; i < state_y.size(); ++i) {
      y(i) = state_y[i];
    }
    integrator->reset(t_start, y);
  }
  const core::IntegratorCounters before = integrator->counters();
  const core::AdvanceStatus status = integrator->advance_to(t_next);
  const core::IntegratorCounters& after = integrator->counters();
  last.steps = after.steps - before.steps;
  last.rhs_evals = after.rhs_evals - before.rhs_evals;
  last.jacobian_evals = after.jacobian_evals - before.jacobian_evals;
  last.failed_steps = after.failed_steps - before.failed_steps;
  const Eigen::VectorXd& x = integrator->state();
  SimTK::Vector& out = state.updY();
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    out[int(i)] = x(i);
  }
  if (status == core::AdvanceStatus::Failure) {
    state.setTime(t_start);
    message = integrator->message();
    primed = false;
    return StepStatus::kIntegratorFailure;
  }
  state.setTime(t_next);
  primed = true;
  return StepStatus::kOk;
}

// Simbody's integrator restarts at every tick too (the held command is not part of its state),
// with the step size it predicted at the end of the previous tick.
StepStatus MultibodyPlant::Impl::advance_rkm(double t_next) {
  if (rkm_next_step > 0) {
    rkm->setInitialStepSize(rkm_next_step);
  }
  rkm->initialize(state);
  rkm->resetAllStatistics();
  // stepTo() also returns at the start of a continuous interval: call it until t_next.
  while (rkm->getTime() < t_next && !rkm->isSimulationOver()) {
    rkm->stepTo(t_next, t_next);
  }
  last.steps = rkm->getNumStepsTaken();
  last.rhs_evals = rkm->getNumRealizations();
  last.failed_steps = rkm->getNumErrorTestFailures() + rkm->getNumConvergenceTestFailures();
  last.restarts = 1;
  if (rkm->isSimulationOver() || rkm->getTime() != t_next) {
    message = "Simbody Runge-Kutta-Merson stopped at t = " + core::format_number(rkm->getTime());
    return StepStatus::kIntegratorFailure;
  }
  state = rkm->getState();
  rkm_next_step = rkm->getPredictedNextStepSize();
  return StepStatus::kOk;
}

MultibodyPlant::MultibodyPlant(const KinematicTree& tree, const PlantOptions& options)
    : impl_(std::make_unique<Impl>(tree, options)) {}
MultibodyPlant::~MultibodyPlant() = default;
MultibodyPlant::MultibodyPlant(MultibodyPlant&&) noexcept = default;
MultibodyPlant& MultibodyPlant::operator=(MultibodyPlant&&) noexcept = default;

void MultibodyPlant::reset(const Eigen::Ref<const Eigen::VectorXd>& q,
                           const Eigen::Ref<const Eigen::VectorXd>& v, double t0_s) {
  require_vector("q", q, nq());
  require_vector("v", v, nv());
  core::require_finite("t0", t0_s);
  Eigen::VectorXd q_reset = q;
  if (impl_->sys->tree.floating_base) {
    const double norm = q_reset.head<4>().norm();
    if (!(norm > 0.0)) {
      throw core::InvalidInput("q", "a zero base quaternion", "a nonzero quaternion q(0..3)");
    }
    q_reset.head<4>() /= norm;
  }
  impl_->set_state(q_reset, v, t0_s);
}

StepStatus MultibodyPlant::step(const Eigen::Ref<const Eigen::VectorXd>& command) {
  require_vector("command", command, impl_->joint_count());
  Actuation& a = impl_->actuation;
  if (a.mode == ServoMode::kTorque) {
    a.held_tau = command;
  } else {
    a.start_q = a.held_q;
    a.start_v = a.held_v;
    a.held_q = command;
    a.held_v.setZero();
    impl_->hold_command_of_tick();
  }
  return impl_->advance();
}

StepStatus MultibodyPlant::step(const Eigen::Ref<const Eigen::VectorXd>& q_star,
                                const Eigen::Ref<const Eigen::VectorXd>& v_star) {
  Actuation& a = impl_->actuation;
  if (a.mode != ServoMode::kPosition) {
    throw std::logic_error("MultibodyPlant::step(q_star, v_star) needs the position servo");
  }
  require_vector("q_star", q_star, impl_->joint_count());
  require_vector("v_star", v_star, impl_->joint_count());
  a.start_q = a.held_q;
  a.start_v = a.held_v;
  a.held_q = q_star;
  a.held_v = v_star;
  impl_->hold_command_of_tick();
  return impl_->advance();
}

double MultibodyPlant::time() const {
  return impl_->t0 + static_cast<double>(impl_->tick) * impl_->options.dt_s;
}
long MultibodyPlant::tick() const {
  return impl_->tick;
}
const Eigen::VectorXd& MultibodyPlant::q() const {
  return impl_->q;
}
const Eigen::VectorXd& MultibodyPlant::v() const {
  return impl_->v;
}
int MultibodyPlant::nq() const {
  return impl_->sys->tree.nq;
}
Eigen::VectorXd MultibodyPlant::q_full() const {
  const SimTK::Vector& q = impl_->state.getQ();
  Eigen::VectorXd out(q.size());
  for (int i = 0; i < q.size(); ++i) {
    out(i) = q[i];
  }
  return out;
}
Eigen::VectorXd MultibodyPlant::v_full() const {
  const SimTK::Vector& u = impl_->state.getU();
  Eigen::VectorXd out(u.size());
  for (int i = 0; i < u.size(); ++i) {
    out(i) = u[i];
  }
  return out;
}
int MultibodyPlant::nv() const {
  return impl_->sys->tree.nv;
}
const std::vector<core::JointInfo>& MultibodyPlant::joints() const {
  return impl_->joints;
}

Eigen::VectorXd MultibodyPlant::actuator_effort() const {
  const Impl& p = *impl_;
  Eigen::VectorXd tau(p.joint_count());
  for (int j = 0; j < p.joint_count(); ++j) {
    const core::JointInfo& joint = p.joints[std::size_t(j)];
    tau(j) = p.actuation.effort(j, p.q(joint.q_index), p.v(joint.v_index), time());
  }
  return tau;
}

double MultibodyPlant::kinetic_energy() const {
  impl_->sys->system.realize(impl_->state, SimTK::Stage::Velocity);
  return impl_->sys->system.calcKineticEnergy(impl_->state);
}

double MultibodyPlant::potential_energy() const {
  impl_->sys->system.realize(impl_->state, SimTK::Stage::Dynamics);
  return impl_->sys->system.calcPotentialEnergy(impl_->state);
}

int MultibodyPlant::frame_index(std::string_view name) const {
  const auto& frames = impl_->sys->tree.frames;
  const auto it = std::find_if(frames.begin(), frames.end(),
                               [&](const TreeFrame& f) { return f.name == name; });
  if (it == frames.end()) {
    throw core::InvalidInput("frame", std::string(name), "frames of the robot (URDF link names)");
  }
  return static_cast<int>(it - frames.begin());
}

Eigen::Isometry3d MultibodyPlant::frame_pose(int frame) const {
  const auto count = static_cast<int>(impl_->sys->tree.frames.size());
  if (frame < 0 || frame >= count) {
    throw std::out_of_range(
        fmt::format("MultibodyPlant::frame_pose: frame {} of {}", frame, count));
  }
  impl_->sys->system.realize(impl_->state, SimTK::Stage::Position);
  return to_eigen(impl_->frame_transform(frame));
}

StationMotion MultibodyPlant::station_motion(int frame, const Eigen::Isometry3d& X_FS) const {
  const Impl& p = *impl_;
  const auto count = static_cast<int>(p.sys->tree.frames.size());
  if (frame < 0 || frame >= count) {
    throw std::out_of_range(
        fmt::format("MultibodyPlant::station_motion: frame {} of {}", frame, count));
  }
  p.sys->system.realize(p.state, SimTK::Stage::Acceleration);
  const std::size_t f = std::size_t(frame);
  const SimTK::MobilizedBody& body = p.sys->matter.getMobilizedBody(p.sys->frame_body[f]);
  const SimTK::Vec3 station = p.sys->frame_placement[f] * to_vec3(X_FS.translation());
  StationMotion out;
  out.pose = to_eigen(body.getBodyTransform(p.state) * p.sys->frame_placement[f]) * X_FS;
  out.angular_velocity_radps = to_eigen(body.getBodyAngularVelocity(p.state));
  out.linear_velocity_mps = to_eigen(body.findStationVelocityInGround(p.state, station));
  out.angular_acceleration_radps2 = to_eigen(body.getBodyAngularAcceleration(p.state));
  out.linear_acceleration_mps2 = to_eigen(body.findStationAccelerationInGround(p.state, station));
  return out;
}

int MultibodyPlant::contact_count() const {
  return static_cast<int>(impl_->foot_frames.size());
}

core::Vector6d MultibodyPlant::contact_wrench(int i) const {
  const Impl& p = *impl_;
  if (i < 0 || i >= contact_count()) {
    throw std::out_of_range(
        fmt::format("MultibodyPlant::contact_wrench: contact {} of {}", i, contact_count()));
  }
  if (p.unilateral) {
    p.sys->system.realize(p.state, SimTK::Stage::Dynamics);
    return p.unilateral->foot_contact(p.state, i).wrench;
  }
  const SimTK::MobilizedBody& body = p.foot_body(i);
  if (p.welds.empty()) {
    p.sys->system.realize(p.state, SimTK::Stage::Velocity);
    const SimTK::SpatialVec w =
        compliant_wrench(p.actuation, p.actuation.feet[std::size_t(i)], body, p.state);
    return to_wrench(w[0], w[1]);
  }
  p.sys->system.realize(p.state, SimTK::Stage::Acceleration);
  // Constrained body 1 of the weld is the foot; Simbody reports constraint forces with the
  // sign opposite to applied forces, at the body origin, in Ground.
  const SimTK::SpatialVec reaction =
      -p.welds[std::size_t(i)].getConstrainedBodyForcesAsVector(p.state)[1];
  const SimTK::Vec3 r_BF = body.getBodyTransform(p.state).R() *
                           p.sys->frame_placement[std::size_t(p.foot_frames[std::size_t(i)])].p();
  return to_wrench(reaction[0] - r_BF % reaction[1], reaction[1]);
}

FootContact MultibodyPlant::foot_contact(int i) const {
  const Impl& p = *impl_;
  if (!p.unilateral) {
    throw std::logic_error("MultibodyPlant::foot_contact needs ContactModel::kUnilateral");
  }
  if (i < 0 || i >= contact_count()) {
    throw std::out_of_range(
        fmt::format("MultibodyPlant::foot_contact: contact {} of {}", i, contact_count()));
  }
  p.sys->system.realize(p.state, SimTK::Stage::Dynamics);
  return p.unilateral->foot_contact(p.state, i);
}

const PlantCounters& MultibodyPlant::last_tick_counters() const {
  return impl_->last;
}
const PlantCounters& MultibodyPlant::total_counters() const {
  return impl_->total;
}
const std::string& MultibodyPlant::message() const {
  return impl_->message;
}
const PlantOptions& MultibodyPlant::options() const {
  return impl_->options;
}

}  // namespace odilab::plants
