// The robot closed loop (studies::Simulation) on odilab's arm: the CSV has the promised columns
// and one row per tick with exact tick times; a QP made infeasible on purpose for a known
// window of ticks is recorded there (status, fallback, summary counts) and the run goes on; an
// interrupted run keeps its finished ticks in simulation.partial.csv.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "odilab/controller/constraints/joint_position_constraint.hpp"
#include "odilab/controller/tasks/posture_task.hpp"
#include "odilab/core/csv_writer.hpp"
#include "odilab/core/error.hpp"
#include "odilab/studies/simulation.hpp"
#include "scratch.hpp"
#include "study_test_support.hpp"

namespace odilab::studies {
namespace {

using testing::CsvTable;
using testing::read_csv_table;
using testing::Scratch;

const plants::KinematicTree& arm7() {
  static const plants::KinematicTree tree =
      plants::make_kinematic_tree(plants::load_urdf(testing::kArm7), false);
  return tree;
}

/// The arm held in torque mode by a posture task (the controller computes gravity through its
/// model), joint 1 bounded by a JointPositionConstraint with the adaptive formulation.
struct HeldArm {
  explicit HeldArm(double t_end, bool contradictory_window = false) {
    SimulationSettings s;
    s.t_end_s = t_end;
    s.plant.servo.mode = plants::ServoMode::kTorque;
    sim = std::make_unique<Simulation>(arm7(), s);
    q0 = Eigen::VectorXd::Zero(7);
    q0 << 0.0, 0.4, 0.0, -0.8, 0.0, 0.5, 0.0;
    controller::TaskGains g{1.0, 25.0, -1.0};
    sim->add_task(std::make_unique<controller::PostureTask>(sim->model(), q0, g, "posture"), "rad");
    auto joint = std::make_unique<controller::JointPositionConstraint>(
        sim->model(), 0.0, std::vector<std::string>{"joint1"}, "joint_position");
    if (contradictory_window) {
      // q1 >= 0.1 and q1 <= -0.1 during [0.1 s, 0.2 s): no acceleration satisfies both rows.
      const auto inside = [](double t) { return t >= 0.1 - 1e-9 && t < 0.2 - 1e-9; };
      joint->set_bounds(
          "joint1",
          [inside](double t) {
            return controller::BoundSignal{inside(t) ? 0.1 : -2.9, 0, 0};
          },
          [inside](double t) {
            return controller::BoundSignal{inside(t) ? -0.1 : 2.9, 0, 0};
          });
    }
    analysis::AdaptiveOdiParameters f;
    f.xi = 1.2;
    f.h_d = 0.04;
    sim->add_constraint(std::move(joint), f, "rad");
    sim->reset(q0, Eigen::VectorXd::Zero(7));
  }
  std::unique_ptr<Simulation> sim;
  Eigen::VectorXd q0;
};

TEST(Simulation, CsvHasThePromisedColumnsAndOneRowPerTick) {
  const Scratch dir;
  HeldArm arm(0.1);
  SimulationRunOptions options;
  options.out_dir = dir.path();
  const SimulationOutcome outcome = arm.sim->run(options);
  EXPECT_EQ(outcome.ticks, 20);
  EXPECT_EQ(outcome.ticks_done, 20);
  EXPECT_FALSE(outcome.interrupted);
  const CsvTable csv = read_csv_table(dir / "simulation.csv");
  EXPECT_FALSE(csv.ragged);
  ASSERT_EQ(csv.rows.size(), 20U);
  std::vector<std::string> promised = {"t_s"};
  for (int j = 1; j <= 7; ++j) {
    promised.push_back("q_joint" + std::to_string(j) + "_rad");
  }
  for (int j = 1; j <= 7; ++j) {
    promised.push_back("v_joint" + std::to_string(j) + "_radps");
  }
  for (int j = 1; j <= 7; ++j) {
    promised.push_back("tau_joint" + std::to_string(j) + "_Nm");
  }
  for (const char* side : {"lower", "upper"}) {
    const std::string p = std::string("joint_position_joint1_") + side;
    for (const char* suffix :
         {"_h_rad", "_hd_radps", "_bound_rad", "_active", "_kp_1ps2", "_kv_1ps", "_h_true_rad"}) {
      promised.push_back(p + suffix);
    }
  }
  for (const char* c :
       {"qp_status", "qp_fallback", "qp_conflict", "qp_iterations", "qp_active_rows",
        "model_time_s", "qp_build_time_s", "qp_solve_time_s", "integration_time_s",
        "posture_error_rad", "joint_position_min_h_true_rad"}) {
    promised.emplace_back(c);
  }
  EXPECT_EQ(csv.header, promised);
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    EXPECT_EQ(csv.num(k, csv.col("t_s")), static_cast<double>(k) * 0.005);
    EXPECT_EQ(csv.rows[k][csv.col("qp_status")], "Optimal");
    // The true margin of the lower row is q1 - (-2.9), from the recorded q (no noise here).
    EXPECT_NEAR(csv.num(k, csv.col("joint_position_joint1_lower_h_true_rad")),
                csv.num(k, csv.col("q_joint1_rad")) + 2.9, 1e-12);
  }
  // The first row is the initial state.
  EXPECT_EQ(csv.num(0, csv.col("q_joint2_rad")), 0.4);
  const nlohmann::json s = nlohmann::json::parse(testing::read_text(dir / "summary.json"));
  EXPECT_EQ(s["ticks_done"], 20);
  EXPECT_EQ(s["qp"]["failures"], 0);
  EXPECT_EQ(s["csv"], "simulation.csv");
}

TEST(Simulation, InfeasibleTicksAreRecordedAndTheRunGoesOn) {
  const Scratch dir;
  HeldArm arm(0.4, true);
  SimulationRunOptions options;
  options.out_dir = dir.path();
  const SimulationOutcome outcome = arm.sim->run(options);
  EXPECT_EQ(outcome.ticks_done, 80);
  const CsvTable csv = read_csv_table(dir / "simulation.csv");
  ASSERT_EQ(csv.rows.size(), 80U);
  long failures = 0;
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    const bool window = k >= 20 && k < 40;  // t in [0.1, 0.2)
    const std::string& status = csv.rows[k][csv.col("qp_status")];
    EXPECT_EQ(status != "Optimal", window) << "tick " << k << ": " << status;
    EXPECT_EQ(csv.rows[k][csv.col("qp_fallback")], window ? "1" : "0") << "tick " << k;
    // The two rows of joint_position contradict each other: the QP's certificate names it.
    EXPECT_EQ(csv.rows[k][csv.col("qp_conflict")], window ? "joint_position" : "") << "tick " << k;
    failures += status != "Optimal" ? 1 : 0;
    for (std::size_t c = 0; c < csv.header.size(); ++c) {
      if (c != csv.col("qp_status") && c != csv.col("qp_conflict")) {
        EXPECT_TRUE(std::isfinite(csv.num(k, c))) << csv.header[c] << " at tick " << k;
      }
    }
  }
  EXPECT_EQ(failures, 20);
  EXPECT_EQ(arm.sim->qp_failures(), 20);
  const nlohmann::json s = nlohmann::json::parse(testing::read_text(dir / "summary.json"));
  EXPECT_EQ(s["qp"]["failures"], 20);
  EXPECT_EQ(s["qp"]["fallback_ticks"], 20);
  EXPECT_EQ(s["qp"]["status_ticks"]["Optimal"], 60);
  EXPECT_EQ(s["qp"]["conflicts"], nlohmann::json({{"joint_position", 20}}));
}

TEST(Simulation, StopKeepsTheFinishedTicksInAPartialCsv) {
  const Scratch dir;
  // A finished run of an earlier invocation must not survive next to the partial one.
  {
    HeldArm first(0.05);
    SimulationRunOptions options;
    options.out_dir = dir.path();
    first.sim->run(options);
  }
  ASSERT_TRUE(std::filesystem::exists(dir / "simulation.csv"));
  HeldArm arm(0.5);
  core::CancellationToken token;
  SimulationRunOptions options;
  options.out_dir = dir.path();
  options.stop_after = 37;
  options.cancel = &token;
  const SimulationOutcome outcome = arm.sim->run(options);
  EXPECT_TRUE(outcome.interrupted);
  EXPECT_EQ(outcome.ticks_done, 37);
  EXPECT_FALSE(std::filesystem::exists(dir / "simulation.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));
  const CsvTable csv = read_csv_table(dir / "simulation.partial.csv");
  EXPECT_FALSE(csv.ragged);
  EXPECT_EQ(csv.rows.size(), 37U);
  const nlohmann::json s = nlohmann::json::parse(testing::read_text(dir / "summary.partial.json"));
  EXPECT_EQ(s["interrupted"], true);
  EXPECT_EQ(s["ticks_done"], 37);
  EXPECT_EQ(s["csv"], "simulation.partial.csv");
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
  }

  // A cancellation token requested before the first tick: nothing run, empty partial file.
  HeldArm again(0.5);
  token.request();
  SimulationRunOptions cancelled;
  cancelled.cancel = &token;
  EXPECT_EQ(again.sim->run(cancelled).ticks_done, 0);
}

TEST(Simulation, BadSettingsNameTheParameter) {
  SimulationSettings s;
  s.dt_s = 0;
  try {
    Simulation sim(arm7(), s);
    FAIL() << "dt = 0 accepted";
  } catch (const core::InvalidInput& e) {
    EXPECT_EQ(e.parameter(), "dt");
  }
  s.dt_s = 0.005;
  s.t_end_s = 1e6;
  try {
    Simulation sim(arm7(), s);
    FAIL() << "2e8 ticks accepted";
  } catch (const core::InvalidInput& e) {
    EXPECT_EQ(e.parameter(), "t_end");
  }
  s.t_end_s = 1;
  s.sensor.noise_sigma_m = -1;
  try {
    Simulation sim(arm7(), s);
    FAIL() << "negative noise accepted";
  } catch (const core::InvalidInput& e) {
    EXPECT_EQ(e.parameter(), "noise_sigma");
  }
}

}  // namespace
}  // namespace odilab::studies
