#pragma once

/// @file
/// The robot studies of `odilab study` (docs/studies.md): a 7-joint arm under the task-space QP
/// controller in closed loop (Simulation), its end effector sent to a set-point behind an
/// obstacle sphere.
///
/// * arm_collision: one collision constraint per checked link against the sphere,
///   d - delta_min >= 0 (eq. 8; group "collision"), and the joint position bounds (eq. 5; group
///   "joint_position"), both with the configured formulation (adaptive, damper, viability,
///   cbf, ...); a frame-position task on the end effector (weight ee_weight) and a posture task
///   towards q0 with a small weight keep the redundancy resolved.
/// * arm_velocity_bound: the same, plus the approach speed of `velocity_link` to the sphere
///   bounded by n'(v_b - v_a) >= v_bound through the velocity ODI of eq. 23 with `gamma`
///   (group "approach"), with sensor noise and torque limits by default.
///
/// Cases of a comparison (`--formulation all`, `--compare NAME=V1,V2`) are independent runs, one
/// subfolder each, summarised by write_comparison().

#include <filesystem>
#include <string>
#include <vector>

#include "odilab/plants/robot_description.hpp"
#include "odilab/studies/simulation.hpp"
#include "odilab/studies/study_config.hpp"

namespace odilab::studies {

/// The robot of a study config: load_urdf(robot_urdf(config.robot)) as a fixed-base tree with
/// every effort limit multiplied by config.effort_scale. Throws core::InvalidInput naming
/// "robot" (or the URDF's own errors).
plants::KinematicTree load_study_robot(const StudyConfig& config);

/// What the comparison table reports of one case.
struct StudyCaseMetrics {
  std::string label;               ///< the case ("adaptive", "gamma=200", ...)
  bool completed = true;           ///< every tick ran (no interruption, no integrator failure)
  double min_distance_m = 0;       ///< min true distance of the checked links to the sphere
  double max_violation_m = 0;      ///< max(0, delta_min - min distance)
  double time_in_violation_s = 0;  ///< time with a link closer than delta_min
  double chattering_mps3 = 0;      ///< chattering index of the collision rows [m/s^3]
  long activations = 0;            ///< activations of the collision rows
  long qp_failures = 0;            ///< ticks whose QP was not solved (fallback used)
  double joint_margin_rad = 0;     ///< min true joint-bound margin [rad] (NaN: no joint rows)
  long joint_activations = 0;      ///< activations of the joint rows
  double final_ee_error_m = 0;     ///< |target - p_ee| at t_end (true state) [m]
  Eigen::Vector3d initial_ee_position = Eigen::Vector3d::Zero();  ///< p_ee at q0 [m]
  Eigen::Vector3d final_ee_position = Eigen::Vector3d::Zero();    ///< p_ee at t_end [m]
  double real_time_factor = 0;                                    ///< simulated s per wall s
  // arm_velocity_bound only (NaN otherwise)
  double max_approach_speed_mps = 0;    ///< max of -n'(v_b - v_a) (true state) [m/s]
  double velocity_violation_mps = 0;    ///< max(0, -min(n'(v_b - v_a) - v_bound)) [m/s]
  double velocity_chattering_mps2 = 0;  ///< chattering index of the approach rows [m/s^2]
};

/// One case of a study: the Simulation of a config, built and reset at q0, at rest.
class ArmStudyCase {
 public:
  /// Validates `config` against the robot (frames, links, q0 size and limits, the obstacle not
  /// touching a checked link at q0) and builds everything. Throws core::InvalidInput naming the
  /// parameter.
  ArmStudyCase(StudyConfig config, const plants::KinematicTree& tree);

  const StudyConfig& config() const noexcept { return config_; }
  Simulation& simulation() noexcept { return *simulation_; }
  const Simulation& simulation() const noexcept { return *simulation_; }

  /// Runs the remaining ticks (Simulation::run) with the study's extras in summary.json.
  SimulationOutcome run(SimulationRunOptions options);
  /// The comparison-table metrics of the ticks done (after run(), of the whole run).
  StudyCaseMetrics metrics(const std::string& label) const;

 private:
  StudyConfig config_;
  std::unique_ptr<Simulation> simulation_;
  int ee_frame_ = -1;
  Eigen::Vector3d initial_ee_ = Eigen::Vector3d::Zero();
};

/// One axis of a comparison: a parameter and its values (as text for StudyConfig::set).
struct CompareAxis {
  std::string name;
  std::vector<std::string> values;
};

/// One case of a comparison: its label, subfolder name and config.
struct StudyCase {
  std::string label;   ///< "adaptive", "gamma=200", "damper noise_sigma=0.0001"
  std::string folder;  ///< "adaptive", "gamma_200", "damper__noise_sigma_0.0001"
  StudyConfig config;
};

/// Parses `NAME=V1,V2,...` (the values of StudyConfig::set, or `all` for formulation); throws
/// core::InvalidInput naming `parameter`.
CompareAxis parse_compare_axis(const std::string& text, const std::string& parameter = "--compare");

/// The product of the axes over `base` (first axis slowest), each value checked by
/// StudyConfig::set and the case validated; no axes: one case labelled by its formulation.
/// Throws core::InvalidInput naming `parameter` and the axis.
std::vector<StudyCase> expand_cases(const StudyConfig& base, const std::vector<CompareAxis>& axes,
                                    const std::string& parameter = "--compare");

/// Writes DIR/comparison.csv (SI units) and DIR/comparison.md (a Markdown table) for `rows`.
void write_comparison(const std::filesystem::path& dir, StudyKind study,
                      const std::vector<StudyCaseMetrics>& rows,
                      const std::string& parameter = "--out");

/// The comparison-table columns of `study` (comparison.csv header).
std::vector<std::string> comparison_columns(StudyKind study);

}  // namespace odilab::studies
