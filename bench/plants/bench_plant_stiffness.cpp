// Plant integrators on stiff robots (issue 16, item 4): every integrator of the plant on every
// case of stiffness the plants meet, at equal accuracy, in one process, so that the ratios of one
// run can be compared.
//
// Cases (the position servo with its default cubic reference, 200 Hz ticks):
// * arm7, iiwa14: tracking q*(t) = q0 + 0.2 sin(2 pi 0.5 t + j) for 2 s under their presets'
//   25 Hz servo (the studies' gains: kp_j = m_j w^2, kd_j = 2 m_j w, m_j = 1 / (M^-1)_jj at q0),
//   without damping and friction, and
//   with the URDF damping plus Coulomb friction c = 1 N m on every joint (smoothed by tanh over
//   v_s = 0.01 rad/s: a slope of 100 N m s/rad);
// * iiwa14 small wrist: the same tracking under a uniform kp = 800 N m/rad, kd = 50 N m s/rad,
//   which joint 7 (1e-3 kg m^2 about its axis) turns into a mode of kd / I = 5e4 1/s;
// * JVRC-1 (floating base, 34 degrees of freedom) in the half-sitting stance of its preset,
//   holding it under the plant's default servo (kp = 1000, kd = 50 on every joint) for 0.2 s, on
//   welded feet, compliant feet (the default 1e6 N/m, 1e4 N m/rad), unilateral contacts (the
//   preset's soles, the default contact law) and, for 0.1 s, unilateral contacts with the default
//   ankle bushing.
//
// Equal accuracy: for each method the loosest rtol of the grid 1e-3, 10^-3.5, ..., 1e-10
// (atol = rtol / 100) whose largest error on q (every coordinate, every tick) against a reference
// run (CVODE BDF at rtol 1e-11, atol 1e-13) is within the target (1e-6 by default). A run is
// abandoned when its CPU time (of the stepping; the plant's construction is not counted) passes
// the cap, and the method is then reported as "> cap" (tighter tolerances cost more). Output: one
// Markdown table row per case and method with the tolerance, the error, the CPU time of the run at
// that tolerance, right-hand sides, Jacobians and steps per tick, and the ratio of its CPU time to
// the best of the case.
//
// Usage: bench_plant_stiffness [--cap SECONDS] [--target ERROR] [--cases NAME,NAME,...]

#include <time.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "odilab/core/data_directory.hpp"
#include "odilab/plants/multibody_plant.hpp"
#include "odilab/plants/robot_description.hpp"
#include "odilab/plants/simbody_robot_model.hpp"
#include "odilab/studies/robot_preset.hpp"

namespace odilab::plants {
namespace {

constexpr double kDt = 0.005;  // s, the plant's default tick

double kInf() {
  return std::numeric_limits<double>::infinity();
}

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

struct Case {
  std::string name;
  std::string description;
  KinematicTree tree;
  PlantOptions options;  // integrator and tolerances set per run
  Eigen::VectorXd q0;
  int ticks = 0;
  /// q*(t), v*(t) of tick k (end of the tick); empty: hold the joint part of q0.
  std::function<void(double t, Eigen::VectorXd& q_star, Eigen::VectorXd& v_star)> reference;
};

struct Outcome {
  bool capped = false;
  bool failed = false;
  std::string message;
  double cpu_s = 0;
  Eigen::MatrixXd q;  // nq x ticks
  PlantCounters counters;
};

Outcome run(const Case& c, PlantIntegrator integrator, double rtol, double cap_s) {
  PlantOptions options = c.options;
  options.integrator = integrator;
  options.rtol = rtol;
  options.atol = rtol * 1e-2;
  Outcome out;
  MultibodyPlant plant(c.tree, options);
  plant.reset(c.q0, Eigen::VectorXd::Zero(plant.nv()));
  const double start = cpu_seconds();  // the stepping only, not the construction
  const Eigen::Index n = Eigen::Index(plant.joints().size());
  Eigen::VectorXd q_star = c.q0.tail(n);
  Eigen::VectorXd v_star = Eigen::VectorXd::Zero(n);
  out.q.resize(plant.nq(), c.ticks);
  for (int k = 0; k < c.ticks; ++k) {
    if (c.reference) {
      c.reference(double(k + 1) * kDt, q_star, v_star);
    }
    if (plant.step(q_star, v_star) != StepStatus::kOk) {
      out.failed = true;
      out.message = plant.message();
      break;
    }
    out.q.col(k) = plant.q();
    if (cpu_seconds() - start > cap_s) {
      out.capped = true;
      break;
    }
  }
  out.cpu_s = cpu_seconds() - start;
  out.counters = plant.total_counters();
  return out;
}

// ---- The cases ------------------------------------------------------------------------------

/// Position servo of bandwidth hz, critically damped, as the studies make it (docs/studies.md,
/// "Servo"): kp_j = m_j w^2, kd_j = 2 m_j w with m_j = 1 / (M^-1)_jj at q, the inertia joint j
/// drives when the others are free.
ServoParameters bandwidth_servo(const KinematicTree& tree, const Eigen::VectorXd& q, double hz) {
  SimbodyRobotModel model(tree);
  model.set_state(q, Eigen::VectorXd::Zero(model.nv()));
  Eigen::MatrixXd M(model.nv(), model.nv());
  model.mass_matrix(M);
  const double w = 2 * std::numbers::pi * hz;
  ServoParameters servo;
  servo.mode = ServoMode::kPosition;
  const auto n = Eigen::Index(model.joints().size());
  servo.kp.resize(n);
  servo.kd.resize(n);
  const Eigen::VectorXd inverse_diagonal = M.inverse().diagonal();
  for (Eigen::Index j = 0; j < n; ++j) {
    const double m = 1 / inverse_diagonal(model.joints()[std::size_t(j)].v_index);
    servo.kp(j) = m * w * w;
    servo.kd(j) = 2 * m * w;
  }
  return servo;
}

/// The robot of a preset with its q0 (fixed base: the joints; floating: base pose, then joints).
struct Robot {
  KinematicTree tree;
  Eigen::VectorXd q0;
  studies::RobotPreset preset;
};

Robot robot(const std::string& preset_name, std::optional<double> friction_nm) {
  Robot r;
  r.preset = studies::find_robot(preset_name, core::data_directory(), "robot");
  UrdfOptions urdf_options;
  urdf_options.collision_meshes = CollisionMeshes::kPathOnly;
  RobotDescription description = load_urdf(r.preset.urdf, urdf_options);
  if (friction_nm) {
    for (JointDescription& joint : description.joints) {
      joint.friction = *friction_nm;
    }
  }
  r.tree = make_kinematic_tree(description, r.preset.floating_base);
  SimbodyRobotModel model(r.tree);
  r.q0 = Eigen::VectorXd::Zero(model.nq());
  if (r.preset.floating_base) {
    r.q0.head<4>() = r.preset.base_orientation;
    r.q0.segment<3>(4) = r.preset.base_position;
  }
  for (const auto& [name, value] : r.preset.q0) {
    for (const core::JointInfo& joint : model.joints()) {
      if (joint.name == name) {
        r.q0(joint.q_index) = value;
      }
    }
  }
  return r;
}

Case arm_case(const std::string& name, const std::string& description,
              const std::string& preset_name, bool friction, bool small_wrist) {
  Robot r = robot(preset_name, friction ? std::optional<double>(1.0) : std::nullopt);
  Case c;
  c.name = name;
  c.description = description;
  c.q0 = r.q0;
  c.tree = r.tree;
  c.ticks = 400;  // 2 s
  if (small_wrist) {
    c.options.servo.mode = ServoMode::kPosition;
    c.options.servo.kp = Eigen::VectorXd::Constant(1, 800.0);
    c.options.servo.kd = Eigen::VectorXd::Constant(1, 50.0);
  } else {
    c.options.servo = bandwidth_servo(r.tree, r.q0, r.preset.servo_bandwidth_hz);
  }
  c.options.use_joint_damping = friction;
  c.options.use_joint_friction = friction;
  const Eigen::VectorXd q0 = r.q0;
  c.reference = [q0](double t, Eigen::VectorXd& q_star, Eigen::VectorXd& v_star) {
    const double w = 2 * std::numbers::pi * 0.5;
    for (Eigen::Index j = 0; j < q_star.size(); ++j) {
      q_star(j) = q0(j) + 0.2 * std::sin(w * t + double(j));
      v_star(j) = 0.2 * w * std::cos(w * t + double(j));
    }
  };
  return c;
}

Case jvrc1_case(const std::string& name, const std::string& description, ContactModel contact,
                bool ankle, int ticks) {
  Robot r = robot("jvrc1", std::nullopt);
  Case c;
  c.name = name;
  c.description = description;
  c.q0 = r.q0;
  c.tree = r.tree;
  c.ticks = ticks;
  c.options.servo.mode = ServoMode::kPosition;  // the default gains: kp 1000, kd 50
  c.options.contacts.model = contact;
  for (const studies::Foot& foot : r.preset.feet) {
    c.options.contacts.feet.push_back(foot.frame);
    c.options.contacts.unilateral.soles.push_back(
        {foot.sole.x_min, foot.sole.x_max, foot.sole.y_min, foot.sole.y_max, foot.sole.z});
  }
  c.options.ankle.enabled = ankle;
  return c;
}

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  cases.push_back(arm_case("arm7", "arm7, 25 Hz servo, tracking, no damping or friction", "arm7",
                           false, false));
  cases.push_back(arm_case("arm7-friction",
                           "arm7, 25 Hz servo, tracking, URDF damping + friction 1 N m", "arm7",
                           true, false));
  cases.push_back(arm_case("iiwa14", "iiwa14, 25 Hz servo, tracking, no damping or friction",
                           "iiwa14", false, false));
  cases.push_back(arm_case("iiwa14-friction",
                           "iiwa14, 25 Hz servo, tracking, URDF damping + friction 1 N m", "iiwa14",
                           true, false));
  cases.push_back(arm_case("iiwa14-wrist",
                           "iiwa14, uniform kp 800, kd 50 (joint 7: 1e-3 kg m^2), tracking",
                           "iiwa14", false, true));
  cases.push_back(jvrc1_case("jvrc1-weld", "JVRC-1 standing on welded feet, 0.2 s",
                             ContactModel::kWeld, false, 40));
  cases.push_back(jvrc1_case("jvrc1-compliant", "JVRC-1 standing on compliant feet, 0.2 s",
                             ContactModel::kCompliant, false, 40));
  cases.push_back(jvrc1_case("jvrc1-unilateral", "JVRC-1 standing on unilateral contacts, 0.2 s",
                             ContactModel::kUnilateral, false, 40));
  cases.push_back(jvrc1_case("jvrc1-unilateral-ankle",
                             "JVRC-1 on unilateral contacts with ankle bushings, 0.1 s",
                             ContactModel::kUnilateral, true, 20));
  return cases;
}

// ---- The comparison -------------------------------------------------------------------------

struct Row {
  PlantIntegrator integrator = PlantIntegrator::kCvodeBdf;
  bool found = false;
  bool capped = false;  // a run passed the cap, or the search its budget
  double rtol = 0;
  double error = 0;
  double cpu_s = 0;
  double rhs_per_tick = 0, jacobians_per_tick = 0, steps_per_tick = 0;
  std::string note;
};

Row search(const Case& c, PlantIntegrator integrator, const Eigen::MatrixXd& reference,
           double target, double cap_s) {
  Row row;
  row.integrator = integrator;
  for (int i = 0; i <= 14; ++i) {
    const double rtol = std::pow(10.0, -3.0 - 0.5 * i);
    const Outcome o = run(c, integrator, rtol, cap_s);
    const double error = o.capped || o.failed ? kInf() : (o.q - reference).cwiseAbs().maxCoeff();
    std::fprintf(stderr, "  %-12s rtol %.1e: %s, error %.2e, %.2f s CPU\n",
                 std::string(to_string(integrator)).c_str(), rtol,
                 o.capped ? "capped" : (o.failed ? "failed" : "done"), error, o.cpu_s);
    if (o.failed && row.note.empty()) {
      row.note = "failed at rtol " + std::to_string(rtol) + ": " + o.message;
    }
    if (o.capped) {
      row.capped = true;
      return row;
    }
    if (error <= target) {
      row.found = true;
      row.rtol = rtol;
      row.error = error;
      row.cpu_s = o.cpu_s;
      row.rhs_per_tick = double(o.counters.rhs_evals) / c.ticks;
      row.jacobians_per_tick = double(o.counters.jacobian_evals) / c.ticks;
      row.steps_per_tick = double(o.counters.steps) / c.ticks;
      return row;
    }
  }
  return row;
}

}  // namespace
}  // namespace odilab::plants

int main(int argc, char** argv) {
  using namespace odilab::plants;
  double cap_s = 15;
  double target = 1e-6;
  std::string only;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--cap") {
      cap_s = std::atof(argv[i + 1]);
    } else if (flag == "--target") {
      target = std::atof(argv[i + 1]);
    } else if (flag == "--cases") {
      only = std::string(",").append(argv[i + 1]).append(",");
    } else {
      std::fprintf(stderr, "usage: %s [--cap SECONDS] [--target ERROR] [--cases NAME,...]\n",
                   argv[0]);
      return 2;
    }
  }
  const PlantIntegrator methods[] = {PlantIntegrator::kCvodeAdams, PlantIntegrator::kCvodeBdf,
                                     PlantIntegrator::kArkodeErk, PlantIntegrator::kArkodeDirk,
                                     PlantIntegrator::kSimbodyRungeKuttaMerson};
  std::printf("cap %.0f s CPU per run, target %.0e on q, reference CVODE BDF at rtol 1e-11\n\n",
              cap_s, target);
  std::printf(
      "| case | method | rtol | error | CPU s | rhs / tick | Jacobians / tick | steps / tick | "
      "CPU / best |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : all_cases()) {
    if (!only.empty() &&
        only.find(std::string(",").append(c.name).append(",")) == std::string::npos) {
      continue;
    }
    std::fprintf(stderr, "%s: %s\n", c.name.c_str(), c.description.c_str());
    const Outcome ref = run(c, PlantIntegrator::kCvodeBdf, 1e-11, 1e9);
    if (ref.failed) {
      std::fprintf(stderr, "  reference failed: %s\n", ref.message.c_str());
      continue;
    }
    std::fprintf(stderr, "  reference: %.2f s CPU, %.1f rhs / tick\n", ref.cpu_s,
                 double(ref.counters.rhs_evals) / c.ticks);
    std::vector<Row> rows;
    double best = std::numeric_limits<double>::infinity();
    for (const PlantIntegrator m : methods) {
      rows.push_back(search(c, m, ref.q, target, cap_s));
      if (rows.back().found) {
        best = std::min(best, rows.back().cpu_s);
      }
    }
    for (const Row& r : rows) {
      const std::string method(to_string(r.integrator));
      if (r.found) {
        std::printf("| %s | %s | %.1e | %.1e | %.3f | %.1f | %.2f | %.1f | %.2f |\n",
                    c.name.c_str(), method.c_str(), r.rtol, r.error, r.cpu_s, r.rhs_per_tick,
                    r.jacobians_per_tick, r.steps_per_tick, r.cpu_s / best);
      } else if (r.capped) {
        std::printf("| %s | %s | | | > %.0f | | | | > %.0f |\n", c.name.c_str(), method.c_str(),
                    cap_s, cap_s / best);
      } else {
        std::printf("| %s | %s | none reaches the target | | | | | | %s |\n", c.name.c_str(),
                    method.c_str(), r.note.c_str());
      }
    }
    std::fflush(stdout);
  }
  return 0;
}
