// The shipped arm_collision_iiwa14 scenario in closed loop on the KUKA iiwa14 (spheres collision
// model; its geometry read from the scenario, not restated here): with the
// adaptive formulation the true distance of the checked links to the obstacle, recomputed from
// the recorded joint positions with the closed-form sphere distance, never goes below delta_min
// by more than 0.1 mm without noise and 1 mm with noise; the collision rows and a joint row
// really activate; the joints stay within their URDF limits; no QP fails. Every formulation
// runs to the end without NaN.
//
// arm_collision_meshes, the same study on arm7 whose collision model is one STL mesh per link:
// the distance of the checked links' meshes to the sphere, recomputed from the recorded joint
// positions with the STL triangles read here (binary STL, no assimp, no qhull: each file is a
// convex hull, so the distance of an outside point to it is the smallest distance to its
// triangles), never goes below delta_min by more than 0.1 mm with the adaptive formulation; the
// study's metric agrees; every formulation runs to the end.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>

#include "mesh_files.hpp"
#include "odilab/core/error.hpp"
#include "odilab/studies/scenario.hpp"
#include "odilab/studies/scenario_run.hpp"
#include "scratch.hpp"
#include "study_test_support.hpp"

namespace odilab::studies {
namespace {

using testing::CaseRun;
using testing::CsvTable;
using testing::read_csv_table;
using testing::run_case;
using testing::Scratch;

/// Short runs: 2.5 s of the shipped iiwa14 scenario.
Scenario iiwa_scenario(analysis::FormulationKind formulation, double noise, double t_end = 2.5) {
  std::filesystem::path file;
  ConfigNode document = load_scenario_document("arm_collision_iiwa14", "test", &file);
  document.erase("comparison");
  apply_setting(document, "formulation", std::string(analysis::to_string(formulation)), "test");
  apply_setting(document, "noise_sigma", core::format_number(noise), "test");
  apply_setting(document, "t_end", core::format_number(t_end), "test");
  return read_scenario(document, file);
}

/// The scenario's geometry, as the test needs it.
struct Geometry {
  std::vector<std::string> links;
  Eigen::Vector3d center;
  double radius = 0;
  double delta_min = 0;
  double h_d = 0;
  long ticks = 0;
};

Geometry geometry(const Scenario& s) {
  Geometry g;
  for (const ConstraintSpec& c : s.constraints) {
    if (c.type == "collision") {
      g.links = c.values.list("links");
      g.delta_min = std::stod(c.values.text("delta_min"));
    }
  }
  const std::vector<double>& p = s.obstacles.front().values.vector("position");
  g.center = {p[0], p[1], p[2]};
  g.radius = s.obstacles.front().values.number("radius");
  g.h_d = 0.04;  // the scenario's h_d of every formulation
  g.ticks = std::lround(s.t_end() / s.dt());
  return g;
}

const GroupReport& group(const CaseReport& r, const std::string& name) {
  for (const GroupReport& g : r.groups) {
    if (g.name == name) {
      return g;
    }
  }
  ADD_FAILURE() << "no group " << name;
  return r.groups.front();
}

void expect_safe_run(const CaseRun& r, const Geometry& c, double tolerance_m) {
  ASSERT_FALSE(r.csv.ragged);
  ASSERT_EQ(static_cast<long>(r.csv.rows.size()), c.ticks);
  const double d =
      testing::min_sphere_distance(r.csv, testing::kIiwa14, c.links, c.center, c.radius);
  EXPECT_GE(d, c.delta_min - tolerance_m);
  // The study's own metric agrees with the independent recomputation over the ticks (the
  // metric also includes the final state t_K, one more sample).
  const double metric = group(r.report, "collision").metrics.min_value;
  EXPECT_LE(metric, d + 1e-9);
  EXPECT_NEAR(metric, d, 2e-4);
  // The scenario is what it claims: the link came within h_d of delta_min and a row activated.
  EXPECT_LT(d, c.delta_min + c.h_d);
  long collision_active = 0;
  long joint_active = 0;
  double closest_joint = 1e9;
  const auto limits = testing::urdf_joint_limits(testing::kIiwa14);
  ASSERT_EQ(limits.size(), 7U);
  for (std::size_t k = 0; k < r.csv.rows.size(); ++k) {
    EXPECT_EQ(r.csv.rows[k][r.csv.col("qp_status")], "Optimal") << "tick " << k;
    for (std::size_t col = 0; col < r.csv.header.size(); ++col) {
      const std::string& name = r.csv.header[col];
      if (name.rfind("collision_", 0) == 0 && name.size() > 7 &&
          name.compare(name.size() - 7, 7, "_active") == 0) {
        collision_active += r.csv.rows[k][col] == "1";
      }
      if (name.rfind("joint_position_", 0) == 0 && name.size() > 7 &&
          name.compare(name.size() - 7, 7, "_active") == 0) {
        joint_active += r.csv.rows[k][col] == "1";
      }
    }
    for (const auto& [joint, bounds] : limits) {
      const double q = r.csv.num(k, r.csv.col("q_" + joint + "_rad"));
      EXPECT_GE(q, bounds.first) << joint << " tick " << k;
      EXPECT_LE(q, bounds.second) << joint << " tick " << k;
      closest_joint = std::min({closest_joint, q - bounds.first, bounds.second - q});
    }
  }
  EXPECT_GT(collision_active, 0);
  EXPECT_GT(joint_active, 0);
  EXPECT_LT(closest_joint, c.h_d);
  EXPECT_EQ(r.qp_failures, 0);
  EXPECT_EQ(r.report.qp_failures, 0);
}

TEST(ArmCollision, AdaptiveKeepsDeltaMinWithoutNoise) {
  const Scratch dir;
  const Scenario s = iiwa_scenario(analysis::FormulationKind::kAdaptiveOdi, 0.0);
  expect_safe_run(run_case(s, dir, "exact"), geometry(s), 1e-4);
}

TEST(ArmCollision, AdaptiveKeepsDeltaMinWithNoise) {
  const Scratch dir;
  const Scenario s = iiwa_scenario(analysis::FormulationKind::kAdaptiveOdi, 1e-4);
  expect_safe_run(run_case(s, dir, "noisy"), geometry(s), 1e-3);
}

TEST(ArmCollision, EveryFormulationRunsToTheEndWithoutNaN) {
  const Scratch dir;
  for (const analysis::FormulationKind kind : analysis::compared_kinds()) {
    const Scenario s = iiwa_scenario(kind, 1e-4, 1.5);
    const std::string name(analysis::to_string(kind));
    const CaseRun r = run_case(s, dir, name);
    ASSERT_EQ(static_cast<long>(r.csv.rows.size()), geometry(s).ticks) << name;
    for (std::size_t k = 0; k < r.csv.rows.size(); ++k) {
      for (std::size_t col = 0; col < r.csv.header.size(); ++col) {
        if (r.csv.header[col] == "qp_conflict") {  // text: empty unless the QP was infeasible
          EXPECT_TRUE(r.csv.rows[k][col].empty() ||
                      r.csv.rows[k][r.csv.col("qp_status")] == "Infeasible")
              << name << " at tick " << k;
        } else if (r.csv.header[col] != "qp_status") {
          ASSERT_TRUE(std::isfinite(r.csv.num(k, col)))
              << name << ": " << r.csv.header[col] << " at tick " << k;
        }
      }
    }
    EXPECT_TRUE(r.report.completed) << name;
    EXPECT_TRUE(std::isfinite(group(r.report, "collision").metrics.min_value)) << name;
    EXPECT_TRUE(std::isfinite(r.report.tasks.front().final_error)) << name;
  }
}

// ---- arm_collision_meshes ---------------------------------------------------------------

using Triangle = std::array<Eigen::Vector3d, 3>;

/// The triangles of a binary STL file (80-byte header, a uint32 count, 50 bytes per triangle:
/// a normal and three vertices as little-endian float32, then 2 attribute bytes).
std::vector<Triangle> read_binary_stl(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_GE(bytes.size(), 84U) << file;
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 80, 4);
  EXPECT_EQ(bytes.size(), 84U + 50U * count) << file;
  std::vector<Triangle> out(count);
  for (std::uint32_t t = 0; t < count; ++t) {
    for (int v = 0; v < 3; ++v) {
      float xyz[3];
      const std::size_t at = 84 + 50 * std::size_t{t} + 12 + 12 * static_cast<std::size_t>(v);
      std::memcpy(xyz, bytes.data() + at, 12);
      out[t][static_cast<std::size_t>(v)] = {xyz[0], xyz[1], xyz[2]};
    }
  }
  return out;
}

Scenario mesh_scenario(analysis::FormulationKind formulation, double t_end) {
  std::filesystem::path file;
  ConfigNode document = load_scenario_document("arm_collision_meshes", "test", &file);
  document.erase("comparison");
  apply_setting(document, "formulation", std::string(analysis::to_string(formulation)), "test");
  apply_setting(document, "t_end", core::format_number(t_end), "test");
  return read_scenario(document, file);
}

TEST(ArmCollisionMeshes, AdaptiveKeepsDeltaMinOnTheMeshesOfTheUrdf) {
  const Scratch dir;
  const Scenario s = mesh_scenario(analysis::FormulationKind::kAdaptiveOdi, 2.5);
  const Geometry g = geometry(s);
  const CaseRun r = run_case(s, dir, "meshes");
  ASSERT_FALSE(r.csv.ragged);
  ASSERT_EQ(static_cast<long>(r.csv.rows.size()), g.ticks);
  // The link frames from the recorded q (each mesh sits at its link frame, origin 0 in the
  // URDF), the triangles from the STL files.
  const std::filesystem::path folder = testing::kSourceDir / "data/robots/arm7_meshes";
  const plants::KinematicTree tree =
      plants::make_kinematic_tree(plants::load_urdf(folder / "odilab_arm7_meshes.urdf"), false);
  plants::SimbodyRobotModel model(tree);
  std::vector<std::pair<int, std::vector<Triangle>>> meshes;
  for (const std::string& link : g.links) {
    meshes.emplace_back(model.frame_index(link),
                        read_binary_stl(folder / "meshes" / (link + ".stl")));
  }
  Eigen::VectorXd q(model.nq());
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < r.csv.rows.size(); ++k) {
    for (std::size_t j = 0; j < model.joints().size(); ++j) {
      q[static_cast<Eigen::Index>(j)] =
          r.csv.num(k, r.csv.col("q_" + model.joints()[j].name + "_rad"));
    }
    model.set_state(q, Eigen::VectorXd::Zero(model.nv()));
    for (const auto& [frame, triangles] : meshes) {
      // The sphere's centre in the link frame: the distance to the hull is frame-invariant.
      const Eigen::Vector3d center = model.frame_pose(frame).inverse() * g.center;
      double to_hull = std::numeric_limits<double>::infinity();
      for (const Triangle& t : triangles) {
        to_hull =
            std::min(to_hull, odilab::test::point_triangle_distance(center, t[0], t[1], t[2]));
      }
      d = std::min(d, to_hull - g.radius);
    }
  }
  EXPECT_GE(d, g.delta_min - 1e-4);
  EXPECT_LT(d, g.delta_min + g.h_d) << "the meshes came within h_d of delta_min";
  const double metric = group(r.report, "collision").metrics.min_value;
  EXPECT_LE(metric, d + 1e-6);  // the metric also sees the final state; STL floats: ~60 nm
  EXPECT_NEAR(metric, d, 2e-4);
  EXPECT_EQ(r.report.qp_failures, 0);
}

TEST(ArmCollisionMeshes, EveryFormulationRunsToTheEnd) {
  const Scratch dir;
  for (const analysis::FormulationKind kind : analysis::compared_kinds()) {
    const std::string name(analysis::to_string(kind));
    const CaseRun r = run_case(mesh_scenario(kind, 1.0), dir, name);
    EXPECT_TRUE(r.report.completed) << name;
    EXPECT_TRUE(std::isfinite(group(r.report, "collision").metrics.min_value)) << name;
  }
}

}  // namespace
}  // namespace odilab::studies
