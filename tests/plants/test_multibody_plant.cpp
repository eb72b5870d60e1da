#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "odilab/core/error.hpp"
#include "odilab/plants/multibody_plant.hpp"
#include "odilab/plants/robot_description.hpp"
#include "odilab/plants/simbody_robot_model.hpp"
#include "test_support.hpp"

namespace odilab::plants {
namespace {

using test::parameter_of;

const std::filesystem::path kRobots = std::filesystem::path(ODILAB_SOURCE_DIR) / "data/robots";
constexpr double kG = 9.81;
constexpr double kPi = std::numbers::pi;

const KinematicTree& iiwa14() {
  static const KinematicTree tree =
      make_kinematic_tree(load_urdf(kRobots / "iiwa14/iiwa14_spheres_collision.urdf"), false);
  return tree;
}

const KinematicTree& jvrc1() {
  static const KinematicTree tree =
      make_kinematic_tree(load_urdf(kRobots / "jvrc1/jvrc1.urdf", test::jvrc1_options()), true);
  return tree;
}

Eigen::VectorXd iiwa_q0() {
  Eigen::VectorXd q(7);
  q << 0.3, 0.6, -0.2, -1.2, 0.3, 0.7, 0.1;
  return q;
}

/// A servo of bandwidth `hz`, critically damped, per joint from the diagonal of M at (q, 0):
/// kp = M_jj w^2, kd = 2 M_jj w (the joint seen alone).
ServoParameters servo_for(const KinematicTree& tree, const Eigen::VectorXd& q, double hz) {
  SimbodyRobotModel model(tree);
  model.set_state(q, Eigen::VectorXd::Zero(model.nv()));
  Eigen::MatrixXd M(model.nv(), model.nv());
  model.mass_matrix(M);
  const int n = static_cast<int>(model.joints().size());
  const double w = 2 * kPi * hz;
  ServoParameters servo;
  servo.mode = ServoMode::kPosition;
  servo.kp.resize(n);
  servo.kd.resize(n);
  for (int j = 0; j < n; ++j) {
    const int vi = model.joints()[std::size_t(j)].v_index;
    servo.kp(j) = M(vi, vi) * w * w;
    servo.kd(j) = 2 * M(vi, vi) * w;
  }
  return servo;
}

// ---- A single pendulum: closed forms --------------------------------------------------------

std::string pendulum_urdf(double damping) {
  return R"(<robot name="pendulum">
  <link name="support"/>
  <joint name="hinge" type="continuous">
    <parent link="support"/><child link="bob"/>
    <origin xyz="0 0 1"/><axis xyz="0 1 0"/>
    <dynamics damping=")" +
         std::to_string(damping) + R"("/>
  </joint>
  <link name="bob">
    <inertial>
      <origin xyz="0 0 -0.5"/><mass value="2"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
</robot>)";
}

constexpr double kBobMass = 2, kBobLength = 0.5, kBobInertia = 0.01;
constexpr double kPivotInertia = kBobInertia + kBobMass * kBobLength * kBobLength;

/// Times at which q crosses zero downwards, by linear interpolation between ticks.
std::vector<double> falling_zero_crossings(MultibodyPlant& plant, int ticks) {
  std::vector<double> crossings;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(1);
  for (int k = 0; k < ticks; ++k) {
    const double t = plant.time(), q = plant.q()(0);
    EXPECT_EQ(plant.step(zero), StepStatus::kOk);
    const double q_next = plant.q()(0);
    if (q > 0 && q_next <= 0) {
      crossings.push_back(t + (plant.time() - t) * q / (q - q_next));
    }
  }
  return crossings;
}

TEST(MultibodyPlantPendulum, SmallAnglePeriodMatchesTheClosedForm) {
  const KinematicTree tree = make_kinematic_tree(parse_urdf(pendulum_urdf(0)), false);
  PlantOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  MultibodyPlant plant(tree, options);
  const double theta0 = 0.01;
  plant.reset(Eigen::VectorXd::Constant(1, theta0), Eigen::VectorXd::Zero(1));
  const std::vector<double> crossings = falling_zero_crossings(plant, 1500);
  ASSERT_GE(crossings.size(), 5u);
  const double period = (crossings.back() - crossings.front()) / double(crossings.size() - 1);
  // T = 2 pi sqrt(I_O / (m g l)) (1 + theta0^2 / 16 + O(theta0^4)).
  const double expected = 2 * kPi * std::sqrt(kPivotInertia / (kBobMass * kG * kBobLength)) *
                          (1 + theta0 * theta0 / 16);
  EXPECT_NEAR(period / expected, 1.0, 1e-6);
}

TEST(MultibodyPlantPendulum, JointDampingDecaysAtTheClosedFormRate) {
  const double damping = 0.02;  // N m s/rad
  const KinematicTree tree = make_kinematic_tree(parse_urdf(pendulum_urdf(damping)), false);
  PlantOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  MultibodyPlant plant(tree, options);
  plant.reset(Eigen::VectorXd::Constant(1, 0.01), Eigen::VectorXd::Zero(1));
  // Linearised: I q'' + b q' + m g l q = 0, envelope exp(-b t / (2 I)); the energy
  // E = I q'^2 / 2 + m g l q^2 / 2 averages the oscillation out to within O(b / (I w)).
  auto energy = [&] { return plant.kinetic_energy() + plant.potential_energy(); };
  const double e_rest = kBobMass * kG * (1 - kBobLength);  // the bob hangs at z = 0.5 m
  const double e0 = energy() - e_rest;
  for (int k = 0; k < 1000; ++k) {
    ASSERT_EQ(plant.step(Eigen::VectorXd::Zero(1)), StepStatus::kOk);
  }
  const double decay = std::log(e0 / (energy() - e_rest)) / plant.time();
  EXPECT_NEAR(decay, damping / kPivotInertia, 0.02 * damping / kPivotInertia);
}

// ---- A slider under the position servo: the servo reference in closed form ----------------

constexpr double kSliderMass = 2;  // kg

std::string slider_urdf() {
  return R"(<robot name="slider">
  <link name="rail"/>
  <joint name="carriage" type="prismatic">
    <parent link="rail"/><child link="cart"/><axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="1e6" velocity="100"/>
  </joint>
  <link name="cart">
    <inertial>
      <mass value="2"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
</robot>)";
}

struct SliderRun {
  std::vector<double> t, x, v;  // after each tick
  PlantCounters counters;
};

/// The slider (horizontal: no gravity along its axis) tracking a reference double-integrated
/// from a held acceleration a, as the studies send it: tick k commands q*_k+1 = a t_k+1^2 / 2,
/// v*_k+1 = a t_k+1. Critically damped 5 Hz servo.
SliderRun slider_run(ReferenceInterpolation interpolation, PlantIntegrator integrator, double a,
                     int ticks) {
  const double w = 2 * kPi * 5;
  PlantOptions options;
  options.integrator = integrator;
  options.rtol = 1e-11;
  options.atol = 1e-13;
  options.servo.mode = ServoMode::kPosition;
  options.servo.kp = Eigen::VectorXd::Constant(1, kSliderMass * w * w);
  options.servo.kd = Eigen::VectorXd::Constant(1, 2 * kSliderMass * w);
  options.servo.interpolation = interpolation;
  MultibodyPlant plant(make_kinematic_tree(parse_urdf(slider_urdf()), false), options);
  plant.reset(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1));
  SliderRun run;
  for (int k = 0; k < ticks; ++k) {
    const double t_next = plant.time() + options.dt_s;
    EXPECT_EQ(plant.step(Eigen::VectorXd::Constant(1, 0.5 * a * t_next * t_next),
                         Eigen::VectorXd::Constant(1, a * t_next)),
              StepStatus::kOk)
        << plant.message();
    run.t.push_back(plant.time());
    run.x.push_back(plant.q()(0));
    run.v.push_back(plant.v()(0));
  }
  run.counters = plant.total_counters();
  return run;
}

/// Largest |x - x_exact| from the second tick on, x_exact the closed form of the servo
/// following q*(t) = a t^2 / 2 exactly (which the cubic reference is from tick 1 on): the
/// tracking error e = q* - x obeys m e'' + kd e' + kp e = m a, critically damped at w, so
/// e = e_ss + (c1 + c2 s) exp(-w s), s = t - t_1, e_ss = m a / kp = a / w^2, from the state at t_1.
double slider_error_to_closed_form(const SliderRun& run, double a) {
  const double w = 2 * kPi * 5;
  const double t1 = run.t[0];
  const double e_ss = a / (w * w);
  const double c1 = 0.5 * a * t1 * t1 - run.x[0] - e_ss;
  const double c2 = (a * t1 - run.v[0]) + w * c1;
  double worst = 0;
  for (std::size_t k = 1; k < run.t.size(); ++k) {
    const double s = run.t[k] - t1;
    const double e = e_ss + (c1 + c2 * s) * std::exp(-w * s);
    worst = std::max(worst, std::abs(run.x[k] - (0.5 * a * run.t[k] * run.t[k] - e)));
  }
  return worst;
}

TEST(MultibodyPlantSlider, CubicReferenceIsTheDoubleIntegralOfTheHeldAcceleration) {
  const double a = 2.0;  // m/s^2
  for (const auto integrator :
       {PlantIntegrator::kCvodeAdams, PlantIntegrator::kCvodeBdf, PlantIntegrator::kArkodeErk,
        PlantIntegrator::kArkodeDirk, PlantIntegrator::kSimbodyRungeKuttaMerson}) {
    const SliderRun run = slider_run(ReferenceInterpolation::kCubic, integrator, a, 200);
    EXPECT_GT(run.x.back(), 0.9);  // 1 s at 2 m/s^2: it travels about 1 m
    EXPECT_LT(slider_error_to_closed_form(run, a), 1e-8) << to_string(integrator);
  }
  // The held reference leads the curve by up to one tick (v dt / 2 on average, ~5 mm here):
  // the closed form does not describe it, which shows that the check above can fail.
  const SliderRun held =
      slider_run(ReferenceInterpolation::kHold, PlantIntegrator::kCvodeAdams, a, 200);
  EXPECT_GT(slider_error_to_closed_form(held, a), 1e-3);
}

TEST(MultibodyPlantSlider, SundialsContinuesOverTheCubicReferenceAndRestartsOverAHeldOne) {
  const int ticks = 200;
  for (const auto integrator : {PlantIntegrator::kCvodeAdams, PlantIntegrator::kCvodeBdf,
                                PlantIntegrator::kArkodeErk, PlantIntegrator::kArkodeDirk}) {
    // Only the first tick after reset() restarts (its reference is the command, held).
    EXPECT_EQ(slider_run(ReferenceInterpolation::kCubic, integrator, 2.0, ticks).counters.restarts,
              1)
        << to_string(integrator);
    EXPECT_EQ(slider_run(ReferenceInterpolation::kHold, integrator, 2.0, ticks).counters.restarts,
              ticks)
        << to_string(integrator);
  }
  EXPECT_EQ(slider_run(ReferenceInterpolation::kCubic, PlantIntegrator::kSimbodyRungeKuttaMerson,
                       2.0, ticks)
                .counters.restarts,
            ticks);
}

TEST(MultibodyPlantSlider, ImplicitMethodsFormAJacobianAfterEveryRestart) {
  // The held reference restarts the integrator at every tick, and both implicit methods then form
  // a new difference-quotient Jacobian at their first step (after CVodeReInit, and after
  // ARKStepReset although that keeps ARKODE's counters and step size); over the cubic reference
  // they continue and keep it for many ticks.
  const int ticks = 200;
  for (const auto integrator : {PlantIntegrator::kCvodeBdf, PlantIntegrator::kArkodeDirk}) {
    const PlantCounters held =
        slider_run(ReferenceInterpolation::kHold, integrator, 2.0, ticks).counters;
    const PlantCounters cubic =
        slider_run(ReferenceInterpolation::kCubic, integrator, 2.0, ticks).counters;
    EXPECT_GE(held.jacobian_evals, ticks) << to_string(integrator);
    EXPECT_LT(cubic.jacobian_evals, ticks / 2) << to_string(integrator);
    EXPECT_GT(cubic.jacobian_evals, 0) << to_string(integrator);
    // Each Jacobian of the slider's 2 states costs 2 right-hand sides, counted in rhs_evals, and
    // every step at least one more.
    EXPECT_GE(held.rhs_evals, 2 * held.jacobian_evals + held.steps) << to_string(integrator);
  }
  EXPECT_EQ(slider_run(ReferenceInterpolation::kHold, PlantIntegrator::kCvodeAdams, 2.0, ticks)
                .counters.jacobian_evals,
            0);
}

TEST(MultibodyPlantSlider, ReferenceInterpolationNamesRoundTrip) {
  for (const auto i : {ReferenceInterpolation::kHold, ReferenceInterpolation::kCubic}) {
    EXPECT_EQ(parse_reference_interpolation(to_string(i)), i);
  }
  EXPECT_EQ(parameter_of([] { (void)parse_reference_interpolation("linear"); }),
            "servo_interpolation");
}

// ---- iiwa14 ----------------------------------------------------------------------------------

TEST(MultibodyPlantIiwa, PassiveEnergyIsConservedWithoutDamping) {
  PlantOptions options;
  options.integrator = PlantIntegrator::kCvodeAdams;  // the cheapest at this tolerance
  options.rtol = 1e-10;
  options.atol = 1e-12;
  options.use_joint_damping = false;
  MultibodyPlant plant(iiwa14(), options);
  plant.reset(iiwa_q0(), Eigen::VectorXd::Zero(7));
  const double e0 = plant.kinetic_energy() + plant.potential_energy();
  double worst = 0, peak_kinetic = 0;
  for (int k = 0; k < 1000; ++k) {  // 5 s
    ASSERT_EQ(plant.step(Eigen::VectorXd::Zero(7)), StepStatus::kOk) << plant.message();
    worst = std::max(worst, std::abs(plant.kinetic_energy() + plant.potential_energy() - e0));
    peak_kinetic = std::max(peak_kinetic, plant.kinetic_energy());
  }
  EXPECT_GT(peak_kinetic, 10.0);  // the arm really falls
  EXPECT_LT(worst / std::abs(e0), 1e-6);
  EXPECT_LT(worst / peak_kinetic, 1e-6);
}

TEST(MultibodyPlantIiwa, DampingOnlyRemovesEnergy) {
  MultibodyPlant plant(iiwa14(), PlantOptions{});  // URDF damping 0.5 N m s/rad per joint
  plant.reset(iiwa_q0(), Eigen::VectorXd::Zero(7));
  double previous = plant.kinetic_energy() + plant.potential_energy();
  for (int k = 0; k < 200; ++k) {
    ASSERT_EQ(plant.step(Eigen::VectorXd::Zero(7)), StepStatus::kOk);
    const double e = plant.kinetic_energy() + plant.potential_energy();
    EXPECT_LE(e, previous + 1e-7) << k;
    previous = e;
  }
}

/// Joint trajectories of the iiwa under a PD servo tracking a slow sine, one column per tick.
Eigen::MatrixXd servo_run(PlantIntegrator integrator, double rtol, int ticks,
                          ReferenceInterpolation interpolation) {
  PlantOptions options;
  options.integrator = integrator;
  options.rtol = rtol;
  options.atol = rtol * 1e-2;
  options.servo = servo_for(iiwa14(), iiwa_q0(), 3.0);
  options.servo.interpolation = interpolation;
  MultibodyPlant plant(iiwa14(), options);
  plant.reset(iiwa_q0(), Eigen::VectorXd::Zero(7));
  Eigen::MatrixXd q(7, ticks);
  const double w = 2 * kPi * 0.5;
  for (int k = 0; k < ticks; ++k) {
    const double t = plant.time() + options.dt_s;
    Eigen::VectorXd q_star(7), v_star(7);
    for (int j = 0; j < 7; ++j) {
      q_star(j) = iiwa_q0()(j) + 0.4 * std::sin(w * t + j);
      v_star(j) = 0.4 * w * std::cos(w * t + j);
    }
    EXPECT_EQ(plant.step(q_star, v_star), StepStatus::kOk) << plant.message();
    EXPECT_GT(plant.last_tick_counters().rhs_evals, 0);
    q.col(k) = plant.q();
  }
  return q;
}

TEST(MultibodyPlantIiwa, SundialsAgreesWithRungeKuttaMersonUnderAPdServo) {
  const int ticks = 400;  // 2 s at 200 Hz
  for (const auto interpolation : {ReferenceInterpolation::kHold, ReferenceInterpolation::kCubic}) {
    const Eigen::MatrixXd reference =
        servo_run(PlantIntegrator::kSimbodyRungeKuttaMerson, 1e-9, ticks, interpolation);
    EXPECT_GT((reference.col(ticks - 1) - reference.col(0)).norm(), 0.1);  // it moves
    for (const auto& [integrator, rtol] : {std::pair{PlantIntegrator::kArkodeErk, 1e-7},
                                           std::pair{PlantIntegrator::kCvodeAdams, 1e-10},
                                           std::pair{PlantIntegrator::kCvodeBdf, 1e-9},
                                           std::pair{PlantIntegrator::kArkodeDirk, 1e-9}}) {
      const double error =
          (servo_run(integrator, rtol, ticks, interpolation) - reference).cwiseAbs().maxCoeff();
      EXPECT_LT(error, 1e-7) << to_string(integrator) << ", " << to_string(interpolation);
    }
  }
}

TEST(MultibodyPlantIiwa, TorqueServoSaturatesAtTheEffortLimits) {
  MultibodyPlant plant(iiwa14(), PlantOptions{});
  plant.reset(iiwa_q0(), Eigen::VectorXd::Zero(7));
  const Eigen::VectorXd huge = Eigen::VectorXd::Constant(7, -1e6);
  ASSERT_EQ(plant.step(huge), StepStatus::kOk);
  const Eigen::VectorXd tau = plant.actuator_effort();
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(tau(j), -plant.joints()[std::size_t(j)].effort_limit);  // 320, ..., 40 N m
  }
  EXPECT_EQ(plant.joints()[0].effort_limit, 320);
  EXPECT_EQ(plant.tick(), 1);
  EXPECT_DOUBLE_EQ(plant.time(), 0.005);
  EXPECT_EQ(plant.total_counters().rhs_evals, plant.last_tick_counters().rhs_evals);
}

TEST(MultibodyPlantIiwa, PositionServoHoldsAgainstGravityWithItsOwnSaturation) {
  PlantOptions options;
  options.servo = servo_for(iiwa14(), iiwa_q0(), 5.0);
  MultibodyPlant held(iiwa14(), options);
  held.reset(iiwa_q0(), Eigen::VectorXd::Zero(7));
  for (int k = 0; k < 400; ++k) {
    ASSERT_EQ(held.step(iiwa_q0()), StepStatus::kOk);
  }
  // At rest the servo's effort is the gravity torque g(q) = N(q, 0) (and the URDF damping
  // does no work): compare with the model's bias forces.
  EXPECT_LT(held.v().cwiseAbs().maxCoeff(), 1e-4);
  SimbodyRobotModel model(iiwa14());
  model.set_state(held.q(), Eigen::VectorXd::Zero(7));
  Eigen::VectorXd gravity(7);
  model.bias_forces(gravity);
  const Eigen::VectorXd tau = held.actuator_effort();
  EXPECT_LT((tau - gravity).cwiseAbs().maxCoeff(), 0.05);  // N m, against |g| up to ~60 N m
  EXPECT_GT(std::abs(tau(1)), 10.0);

  options.servo.effort_limit = Eigen::VectorXd::Constant(1, 1.0);  // far below gravity
  MultibodyPlant weak(iiwa14(), options);
  weak.reset(iiwa_q0(), Eigen::VectorXd::Zero(7));
  for (int k = 0; k < 100; ++k) {
    ASSERT_EQ(weak.step(iiwa_q0()), StepStatus::kOk);
  }
  EXPECT_GT((weak.q() - iiwa_q0()).cwiseAbs().maxCoeff(), 0.1);  // the arm falls
  EXPECT_LE(weak.actuator_effort().cwiseAbs().maxCoeff(), 1.0);
}

TEST(MultibodyPlantIiwa, RejectsBadInputNamingIt) {
  auto build = [](const PlantOptions& o) { return [o] { MultibodyPlant p(iiwa14(), o); }; };
  PlantOptions o;
  o.dt_s = 0;
  EXPECT_EQ(parameter_of(build(o)), "dt");
  o = {};
  o.rtol = -1;
  EXPECT_EQ(parameter_of(build(o)), "rtol");
  o = {};
  o.servo.kp = Eigen::VectorXd::Ones(3);
  EXPECT_EQ(parameter_of(build(o)), "servo.kp");
  o = {};
  o.servo.kd = Eigen::VectorXd::Constant(1, -1);
  EXPECT_EQ(parameter_of(build(o)), "servo.kd");
  o = {};
  o.servo.effort_limit = Eigen::VectorXd::Constant(1, std::nan(""));
  EXPECT_EQ(parameter_of(build(o)), "servo.effort_limit");
  o = {};
  o.contacts.model = ContactModel::kWeld;
  EXPECT_EQ(parameter_of(build(o)), "contacts.feet");
  o.contacts.feet = {"no_such_link"};
  EXPECT_EQ(parameter_of(build(o)), "contacts.feet");
  o = {};
  o.friction_velocity = 0;
  EXPECT_EQ(parameter_of(build(o)), "friction_velocity");
  EXPECT_EQ(parse_plant_integrator("simbody-rkm"), PlantIntegrator::kSimbodyRungeKuttaMerson);
  EXPECT_EQ(parse_plant_integrator("arkode-dirk"), PlantIntegrator::kArkodeDirk);
  EXPECT_EQ(to_string(PlantIntegrator::kArkodeDirk), "arkode-dirk");
  EXPECT_EQ(parameter_of([] { parse_plant_integrator("euler"); }), "integrator");

  MultibodyPlant plant(iiwa14(), PlantOptions{});
  EXPECT_EQ(parameter_of([&] { plant.reset(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(7)); }),
            "q");
  EXPECT_EQ(parameter_of([&] { (void)plant.step(Eigen::VectorXd::Zero(8)); }), "command");
  EXPECT_EQ(parameter_of([&] { (void)plant.step(Eigen::VectorXd::Constant(7, INFINITY)); }),
            "command");
  EXPECT_THROW((void)plant.step(Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7)),
               std::logic_error);
}

// ---- JVRC-1 on its feet ----------------------------------------------------------------------

const std::vector<std::string> kFeet = {"R_ANKLE_P_S", "L_ANKLE_P_S"};

/// Knees bent, flat feet, arms slightly away from the body; base 0.8 m up.
Eigen::VectorXd jvrc1_posture(const MultibodyPlant& plant) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(plant.nq());
  q(0) = 1;
  q(6) = 0.8;
  for (const core::JointInfo& joint : plant.joints()) {
    const std::string& n = joint.name;
    double value = 0;
    if (n.ends_with("HIP_P") || n.ends_with("ANKLE_P")) {
      value = -0.4;
    } else if (n.ends_with("KNEE")) {
      value = 0.8;
    } else if (n == "R_SHOULDER_R") {
      value = -0.3;
    } else if (n == "L_SHOULDER_R") {
      value = 0.3;
    } else if (n.ends_with("ELBOW_P")) {
      value = -0.5;
    }
    q(joint.q_index) = value;
  }
  return q;
}

Eigen::VectorXd joint_part(const MultibodyPlant& plant, const Eigen::VectorXd& q) {
  return q.tail(static_cast<Eigen::Index>(plant.joints().size()));
}

/// On welded feet the robot is an inverted pendulum on its ankles (m g h ~ 500 N m/rad): the
/// legs need stiffer, more damped servos than the free joints' 5 Hz.
PlantOptions jvrc1_options(const MultibodyPlant& plant, ContactModel contact) {
  PlantOptions options;
  options.rtol = 1e-6;
  options.atol = 1e-8;
  options.contacts.model = contact;
  options.contacts.feet = kFeet;
  // Softer feet than the defaults (k = 1e6 N/m on a ~1 kg foot is a ~160 Hz mode) keep the
  // test short; ERK copes with them better than CVODE Adams restarted every tick.
  if (contact == ContactModel::kCompliant) {
    options.integrator = PlantIntegrator::kArkodeErk;
    options.contacts.stiffness_n_per_m = 1e5;
    options.contacts.damping_ns_per_m = 1e3;
  }
  options.servo = servo_for(jvrc1(), jvrc1_posture(plant), 5.0);
  for (std::size_t j = 0; j < plant.joints().size(); ++j) {
    const std::string& n = plant.joints()[j].name;
    if (n.find("HIP") != n.npos || n.find("KNEE") != n.npos || n.find("ANKLE") != n.npos) {
      options.servo.kp(Eigen::Index(j)) = std::max(options.servo.kp(Eigen::Index(j)), 2000.0);
      options.servo.kd(Eigen::Index(j)) = std::max(options.servo.kd(Eigen::Index(j)), 300.0);
    }
  }
  return options;
}

/// The plant of JVRC-1 on its feet, reset to the posture at rest.
MultibodyPlant standing_jvrc1(ContactModel contact) {
  const MultibodyPlant probe(jvrc1(), PlantOptions{});
  MultibodyPlant plant(jvrc1(), jvrc1_options(probe, contact));
  plant.reset(jvrc1_posture(plant), Eigen::VectorXd::Zero(plant.nv()));
  return plant;
}

/// Sum of the contact wrenches about the centre of mass, and the weight m g.
struct Balance {
  Eigen::Vector3d force, moment_about_com;
  double weight;
};

Balance contact_balance(const MultibodyPlant& plant, const KinematicTree& tree) {
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  for (const TreeBody& body : tree.bodies) {
    const Eigen::Isometry3d X = plant.frame_pose(plant.frame_index(body.name));
    mass += body.inertial.mass_kg;
    com += body.inertial.mass_kg * (X * body.inertial.com_m);
  }
  com /= mass;
  Balance b{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), mass * kG};
  for (int i = 0; i < plant.contact_count(); ++i) {
    const core::Vector6d w = plant.contact_wrench(i);
    const Eigen::Vector3d p =
        plant.frame_pose(plant.frame_index(kFeet[std::size_t(i)])).translation();
    b.force += w.tail<3>();
    b.moment_about_com += w.head<3>() + (p - com).cross(w.tail<3>());
  }
  return b;
}

TEST(MultibodyPlantJvrc1, WeldedFeetDoNotMoveWhileTheArmsSwing) {
  MultibodyPlant plant = standing_jvrc1(ContactModel::kWeld);
  const double dt = plant.options().dt_s;
  std::vector<Eigen::Isometry3d> feet0;
  feet0.reserve(kFeet.size());
  for (const std::string& foot : kFeet) {
    feet0.push_back(plant.frame_pose(plant.frame_index(foot)));
  }
  const Eigen::VectorXd q_joint0 = joint_part(plant, plant.q());
  const int n = static_cast<int>(plant.joints().size());
  std::vector<int> shoulders;
  for (int j = 0; j < n; ++j) {
    if (plant.joints()[std::size_t(j)].name.ends_with("SHOULDER_P")) {
      shoulders.push_back(j);
    }
  }
  ASSERT_EQ(shoulders.size(), 2u);
  double worst_position = 0, worst_angle = 0, worst_norm = 0, swing = 0;
  const double w = 2 * kPi;       // 1 Hz swing, 0.5 rad
  for (int k = 0; k < 60; ++k) {  // 0.3 s
    const double t = plant.time() + dt;
    Eigen::VectorXd q_star = q_joint0, v_star = Eigen::VectorXd::Zero(n);
    for (int j : shoulders) {
      q_star(j) += 0.5 * std::sin(w * t);
      v_star(j) = 0.5 * w * std::cos(w * t);
    }
    ASSERT_EQ(plant.step(q_star, v_star), StepStatus::kOk) << plant.message();
    for (std::size_t i = 0; i < kFeet.size(); ++i) {
      const Eigen::Isometry3d X = plant.frame_pose(plant.frame_index(kFeet[i]));
      worst_position = std::max(worst_position, (X.translation() - feet0[i].translation()).norm());
      worst_angle = std::max(worst_angle,
                             Eigen::AngleAxisd(X.linear() * feet0[i].linear().transpose()).angle());
    }
    worst_norm = std::max(worst_norm, std::abs(plant.q().head<4>().norm() - 1));
    swing = std::max(swing,
                     std::abs(joint_part(plant, plant.q())(shoulders[0]) - q_joint0(shoulders[0])));
  }
  EXPECT_GT(swing, 0.3);  // the arms really swing
  EXPECT_LT(worst_position, 1e-9);
  EXPECT_LT(worst_angle, 1e-9);
  // The projection after each tick keeps the quaternion's norm within the constraint
  // tolerance (1e-10): 9.4e-11 measured with the cubic servo reference, below 1e-12 with the
  // held one.
  EXPECT_LE(worst_norm, plant.options().constraint_tolerance);
}

// With the cubic servo reference the integrator continues across a tick whose projection onto
// the constraints (welds, unit quaternion, mimic couplers) moves the state by no more than
// atol: BDF keeps its order, step and Jacobian. The run restarts on few ticks (4 of 60
// measured), forms fewer Jacobians than ticks, and stays within 1e-6 rad and m of the same
// swing integrated at a tolerance 100 times tighter.
TEST(MultibodyPlantJvrc1, TheIntegratorContinuesAcrossTicksWhoseProjectionMovesLessThanAtol) {
  const MultibodyPlant probe(jvrc1(), PlantOptions{});
  PlantOptions options = jvrc1_options(probe, ContactModel::kWeld);
  options.integrator = PlantIntegrator::kCvodeBdf;
  const auto swing = [&](double rtol) {
    PlantOptions o = options;
    o.rtol = rtol;
    o.atol = rtol / 100;
    MultibodyPlant plant(jvrc1(), o);
    plant.reset(jvrc1_posture(plant), Eigen::VectorXd::Zero(plant.nv()));
    const Eigen::VectorXd q_joint0 = joint_part(plant, plant.q());
    const int n = static_cast<int>(plant.joints().size());
    for (int k = 0; k < 60; ++k) {  // 0.3 s of a 1 Hz, 0.5 rad swing of both shoulders
      const double t = plant.time() + o.dt_s;
      Eigen::VectorXd q_star = q_joint0, v_star = Eigen::VectorXd::Zero(n);
      for (int j = 0; j < n; ++j) {
        if (plant.joints()[std::size_t(j)].name.ends_with("SHOULDER_P")) {
          q_star(j) += 0.5 * std::sin(2 * kPi * t);
          v_star(j) = 0.5 * 2 * kPi * std::cos(2 * kPi * t);
        }
      }
      EXPECT_EQ(plant.step(q_star, v_star), StepStatus::kOk) << plant.message();
    }
    return std::make_pair(Eigen::VectorXd(plant.q()), plant.total_counters());
  };
  const auto [q, counters] = swing(1e-6);
  const auto [q_tight, counters_tight] = swing(1e-8);
  EXPECT_LT(counters.restarts, 15) << "of 60 ticks";
  EXPECT_LT(counters.jacobian_evals, 30) << "over 60 ticks";
  EXPECT_LT((q - q_tight).lpNorm<Eigen::Infinity>(), 1e-6)
      << "restarts " << counters.restarts << " and " << counters_tight.restarts;
}

void expect_balance_after_settling(ContactModel contact, double tolerance) {
  MultibodyPlant plant = standing_jvrc1(contact);
  const Eigen::VectorXd q_star = joint_part(plant, plant.q());
  for (int k = 0; k < 200; ++k) {  // 1 s: the servo settles to |v| ~ 1e-3
    ASSERT_EQ(plant.step(q_star), StepStatus::kOk) << plant.message();
  }
  const Balance b = contact_balance(plant, jvrc1());
  EXPECT_NEAR(b.weight, 62.4 * kG, 1e-9);  // the masses of jvrc1.urdf add up to 62.4 kg
  EXPECT_LT((b.force - Eigen::Vector3d(0, 0, b.weight)).norm(), tolerance * b.weight);
  EXPECT_LT(b.moment_about_com.norm(), tolerance * b.weight);  // [N m] against m g [N] x 1 m
}

// At rest the contact wrenches carry the weight exactly; the residual motion after 1 s of
// settling (momentum rate) bounds the check at 1e-3 m g.
TEST(MultibodyPlantJvrc1, WeldWrenchesBalanceGravityAtRest) {
  expect_balance_after_settling(ContactModel::kWeld, 1e-3);
}

TEST(MultibodyPlantJvrc1, CompliantFeetCarryTheWeightAtRest) {
  expect_balance_after_settling(ContactModel::kCompliant, 1e-3);
}

}  // namespace
}  // namespace odilab::plants
