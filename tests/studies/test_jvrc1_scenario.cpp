// The JVRC-1 preset in a scenario: a floating base on welded feet, with the 10 finger joints
// that mimic another (no coordinate of their own). The feet poses computed from the recorded
// state by forward kinematics stay where the welds hold them, the stance joints start at the
// preset's q0, and a mimic joint named in initial_state.q is refused naming its leader.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "odilab/core/error.hpp"
#include "odilab/plants/simbody_robot_model.hpp"
#include "odilab/studies/config_node.hpp"
#include "odilab/studies/scenario.hpp"
#include "odilab/studies/scenario_run.hpp"
#include "scratch.hpp"
#include "study_test_support.hpp"

namespace odilab::studies {
namespace {

using testing::read_csv_table;
using testing::Scratch;

const char* kStanding = R"(robot: jvrc1
t_end: 0.2
contacts:
  model: weld
tasks:
  - {type: posture, weight: 0.1, stiffness: 9}
constraints:
  - {type: joint_position, margin: 0.01}
)";

Scenario scenario_of(const std::string& text, const Scratch& dir) {
  return read_scenario(parse_yaml(text, "jvrc1.yaml"), dir / "jvrc1.yaml");
}

TEST(Jvrc1Scenario, WeldedFeetStayWhereTheyStartAndTheStanceIsThePresets) {
  const Scratch dir;
  const Scenario s = scenario_of(kStanding, dir);
  ASSERT_TRUE(s.tree.floating_base);
  ASSERT_EQ(s.tree.mimic_joints.size(), 10U);
  ScenarioRun study(s);
  SimulationRunOptions options;
  options.out_dir = dir / "out";
  const SimulationOutcome outcome = study.run(options);
  ASSERT_EQ(outcome.ticks_done, 40);
  const testing::CsvTable csv = read_csv_table(dir / "out" / "simulation.csv");
  ASSERT_FALSE(csv.ragged);
  ASSERT_EQ(csv.rows.size(), 40U);

  plants::SimbodyRobotModel model(s.tree);
  const auto q_of_row = [&](std::size_t r) {
    return testing::recorded_configuration(model, csv, r);
  };
  // The stance of the preset (data/robots/jvrc1/jvrc1.robot.yaml, mc_rtc's half-sitting).
  const Eigen::VectorXd q_first = q_of_row(0);
  for (const core::JointInfo& j : model.joints()) {
    if (j.name == "R_KNEE" || j.name == "L_KNEE") {
      EXPECT_NEAR(q_first[j.q_index], 0.72, 1e-3) << j.name;
    }
  }
  EXPECT_NEAR(q_first[6], 0.8275, 2e-3);  // base height
  for (const char* foot : {"R_ANKLE_P_S", "L_ANKLE_P_S"}) {
    SCOPED_TRACE(foot);
    const int f = model.frame_index(foot);
    model.set_state(q_first, Eigen::VectorXd::Zero(model.nv()));
    const Eigen::Isometry3d start = model.frame_pose(f);
    for (std::size_t r = 1; r < csv.rows.size(); ++r) {
      model.set_state(q_of_row(r), Eigen::VectorXd::Zero(model.nv()));
      const Eigen::Isometry3d pose = model.frame_pose(f);
      // The plant projects onto the welds to constraint_tolerance (1e-10) after every tick; the
      // CSV's shortest round-trip numbers lose nothing.
      EXPECT_LT((pose.translation() - start.translation()).norm(), 1e-7) << "row " << r;
      EXPECT_LT(Eigen::AngleAxisd(pose.linear() * start.linear().transpose()).angle(), 1e-7)
          << "row " << r;
    }
  }
}

// JVRC-1 on unilateral feet (corner spheres against the ground, Coulomb friction), placed so
// that its lowest sole corner touches the ground, standing under its posture task: the ground
// carries its weight, each centre of pressure lies within its sole, and the feet stay in
// contact; likewise with the ankle bushings (in the plant only).
TEST(Jvrc1Scenario, OnUnilateralFeetTheGroundCarriesTheWeightWithinTheSoles) {
  for (const bool ankle : {false, true}) {
    SCOPED_TRACE(ankle ? "ankle bushings" : "rigid ankles");
    const Scratch dir;
    std::string text = kStanding;
    text.replace(text.find("t_end: 0.2"), 10, "t_end: 0.3");
    text.replace(text.find("model: weld"), 11,
                 std::string("model: unilateral\n  ankle_flexibility: ") + (ankle ? "1" : "0") +
                     "\nplant:\n  integrator: cvode-bdf");
    const Scenario s = scenario_of(text, dir);
    ScenarioRun study(s);
    SimulationRunOptions options;
    options.out_dir = dir / "out";
    ASSERT_EQ(study.run(options).ticks_done, 60);
    const testing::CsvTable csv = read_csv_table(dir / "out" / "simulation.csv");
    ASSERT_FALSE(csv.ragged);

    plants::SimbodyRobotModel model(s.tree);
    const double weight = model.total_mass() * 9.81;
    const auto q_of_row = [&](std::size_t r) {
      return testing::recorded_configuration(model, csv, r);
    };
    // At t = 0 the lowest corner of the two soles is on the ground (z = 0).
    model.set_state(q_of_row(0), Eigen::VectorXd::Zero(model.nv()));
    double lowest = 1e9;
    for (const Foot& f : s.robot.feet) {
      const Eigen::Isometry3d pose = model.frame_pose(model.frame_index(f.frame));
      for (const Eigen::Vector3d& corner : f.sole.corners()) {
        lowest = std::min(lowest, (pose * corner).z());
      }
    }
    EXPECT_NEAR(lowest, 0.0, 1e-9);
    // Over the last 0.1 s (after the first landing) the normal forces sum to the weight on
    // average (the rest is m times the centre of mass's vertical acceleration).
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t r = 40; r < csv.rows.size(); ++r, ++n) {
      double fz = 0;
      for (const Foot& f : s.robot.feet) {
        fz += csv.num(r, csv.col(f.frame + "_force_z_N"));
        // The centre of pressure of a foot in contact lies within its sole's rectangle, seen
        // in the sole's frame (from the recorded q by forward kinematics).
        if (csv.num(r, csv.col(f.frame + "_in_contact")) != 1.0) {
          ADD_FAILURE() << f.frame << " lifted at row " << r;
          continue;
        }
        model.set_state(q_of_row(r), Eigen::VectorXd::Zero(model.nv()));
        const Eigen::Isometry3d pose = model.frame_pose(model.frame_index(f.frame));
        const Eigen::Vector3d cop(csv.num(r, csv.col(f.frame + "_cop_x_m")),
                                  csv.num(r, csv.col(f.frame + "_cop_y_m")),
                                  csv.num(r, csv.col(f.frame + "_cop_z_m")));
        const Eigen::Vector3d local = pose.inverse() * cop;
        // With the ankle bushing the sole turns by a few mrad against the ankle frame.
        const double tolerance = ankle ? 2e-3 : 1e-6;
        EXPECT_GE(local.x(), f.sole.x_min - tolerance) << f.frame << " row " << r;
        EXPECT_LE(local.x(), f.sole.x_max + tolerance) << f.frame << " row " << r;
        EXPECT_GE(local.y(), f.sole.y_min - tolerance) << f.frame << " row " << r;
        EXPECT_LE(local.y(), f.sole.y_max + tolerance) << f.frame << " row " << r;
      }
      sum += fz;
    }
    EXPECT_NEAR(sum / static_cast<double>(n), weight, 0.02 * weight);
  }
}

TEST(Jvrc1Scenario, AMimicJointInTheInitialStateIsRefusedNamingItsLeader) {
  const Scratch dir;
  const Scenario s =
      scenario_of(std::string(kStanding) + "initial_state:\n  q: {R_LTHUMB: 0.1}\n", dir);
  try {
    const ScenarioRun study(s);
    FAIL() << "accepted a mimic joint's position";
  } catch (const core::InvalidInput& e) {
    EXPECT_EQ(e.parameter(), "initial_state.q.R_LTHUMB");
    EXPECT_NE(std::string(e.what()).find("R_LTHUMB mimics R_UTHUMB: set R_UTHUMB"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace odilab::studies
