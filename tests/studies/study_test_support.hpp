#pragma once

/// @file
/// Helpers of the robot-study tests: CSV files read as text (no odilab code), the robots'
/// files, and the true distance of a link's collision spheres to a sphere computed from the
/// recorded joint positions with an independent model query (frame poses) and the closed form
/// |c_a - c_b| - r_a - r_b, never through the controller's collision code.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "odilab/plants/robot_description.hpp"
#include "odilab/plants/simbody_robot_model.hpp"
#include "odilab/studies/scenario_run.hpp"
#include "scratch.hpp"

namespace odilab::studies::testing {

inline const std::filesystem::path kSourceDir(ODILAB_SOURCE_DIR);
inline const std::filesystem::path kIiwa14 =
    kSourceDir / "data/robots/iiwa14/iiwa14_spheres_collision.urdf";
inline const std::filesystem::path kArm7 = kSourceDir / "data/robots/arm7/odilab_arm7.urdf";

/// A CSV file: header and rows of text fields.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  bool ragged = false;  ///< some row has a different number of fields than the header

  std::size_t col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << "no column " << name;
    return it == header.end() ? 0 : static_cast<std::size_t>(it - header.begin());
  }
  bool has(const std::string& name) const {
    return std::find(header.begin(), header.end(), name) != header.end();
  }
  double num(std::size_t row, std::size_t c) const { return std::stod(rows[row][c]); }
};

inline std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string field;
  while (std::getline(s, field, ',')) {
    out.push_back(field);
  }
  if (!line.empty() && line.back() == ',') {
    out.emplace_back();
  }
  return out;
}

inline CsvTable read_csv_table(const std::filesystem::path& path) {
  CsvTable t;
  std::ifstream in(path);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first) {
      t.header = split_csv_line(line);
      first = false;
      continue;
    }
    t.rows.push_back(split_csv_line(line));
    t.ragged = t.ragged || t.rows.back().size() != t.header.size();
  }
  return t;
}

/// The configuration recorded in `row` of a simulation.csv: a floating base's 7 coordinates
/// (q_base_qw_1 .. q_base_z_m), then every joint's by its q_NAME_rad column (revolute joints).
inline Eigen::VectorXd recorded_configuration(const core::RobotModel& model, const CsvTable& csv,
                                              std::size_t row) {
  Eigen::VectorXd q(model.nq());
  if (model.floating_base()) {
    const char* base[] = {"q_base_qw_1", "q_base_qx_1", "q_base_qy_1", "q_base_qz_1",
                          "q_base_x_m",  "q_base_y_m",  "q_base_z_m"};
    for (Eigen::Index i = 0; i < 7; ++i) {
      q[i] = csv.num(row, csv.col(base[i]));
    }
  }
  for (const core::JointInfo& j : model.joints()) {
    q[j.q_index] = csv.num(row, csv.col("q_" + j.name + "_rad"));
  }
  return q;
}

/// The limits (lower, upper) of every joint with a <limit> element, by name, read from the URDF
/// file's text (not through odilab's loader).
inline std::map<std::string, std::pair<double, double>> urdf_joint_limits(
    const std::filesystem::path& urdf) {
  const std::string xml = read_text(urdf);
  std::map<std::string, std::pair<double, double>> out;
  std::size_t pos = 0;
  while ((pos = xml.find("<joint name=\"", pos)) != std::string::npos) {
    const std::size_t name_end = xml.find('"', pos + 13);
    const std::string name = xml.substr(pos + 13, name_end - pos - 13);
    const std::size_t end = xml.find("</joint>", pos);
    const std::size_t limit = xml.find("<limit ", pos);
    pos = name_end;
    if (limit >= end) {
      continue;
    }
    const std::string tag = xml.substr(limit, xml.find("/>", limit) - limit);
    const auto attr = [&](const std::string& key) {
      return std::stod(tag.substr(tag.find(" " + key + "=\"") + key.size() + 3));
    };
    out[name] = {attr("lower"), attr("upper")};
  }
  return out;
}

/// One scenario case run with its files in DIR/NAME: simulation.csv, summary.json's
/// qp.failures, the study's report and the robot's tree.
struct CaseRun {
  CsvTable csv;
  long qp_failures = -1;
  CaseReport report;
  plants::KinematicTree tree;
};

inline CaseRun run_case(const Scenario& scenario, const Scratch& dir, const std::string& name) {
  ScenarioRun study(scenario);
  SimulationRunOptions options;
  options.out_dir = dir / name;
  const SimulationOutcome outcome = study.run(options);
  EXPECT_EQ(outcome.ticks_done, outcome.ticks);
  CaseRun r;
  r.csv = read_csv_table(dir / name / "simulation.csv");
  r.qp_failures =
      nlohmann::json::parse(read_text(dir / name / "summary.json"))["qp"]["failures"].get<long>();
  r.report = study.report(name);
  r.tree = scenario.tree;
  return r;
}

/// Smallest distance over the CSV's ticks between the spheres of `links` and a sphere
/// (center, radius), from the q_* columns (fixed-base robot).
inline double min_sphere_distance(const CsvTable& csv, const std::filesystem::path& urdf,
                                  const std::vector<std::string>& links,
                                  const Eigen::Vector3d& center, double radius) {
  const plants::KinematicTree tree = plants::make_kinematic_tree(plants::load_urdf(urdf), false);
  plants::SimbodyRobotModel model(tree);
  std::vector<std::size_t> q_cols;
  for (const auto& j : model.joints()) {
    q_cols.push_back(csv.col("q_" + j.name + "_rad"));
  }
  Eigen::VectorXd q(model.nq());
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(model.nv());
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    for (std::size_t j = 0; j < q_cols.size(); ++j) {
      q[static_cast<Eigen::Index>(j)] = csv.num(r, q_cols[j]);
    }
    model.set_state(q, v);
    for (const auto& shape : model.collision_shapes()) {
      if (std::find(links.begin(), links.end(), shape.link) == links.end()) {
        continue;
      }
      EXPECT_EQ(shape.type, core::ShapeType::kSphere);
      const Eigen::Vector3d c = model.frame_pose(shape.frame) * shape.placement.translation();
      best = std::min(best, (c - center).norm() - shape.radius - radius);
    }
  }
  return best;
}

}  // namespace odilab::studies::testing
