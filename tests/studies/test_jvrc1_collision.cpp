// The shipped jvrc1_collision scenario (the seed paper's Fig. 4 and 5 on JVRC-1: both forearms
// brought down against the waist, encoder noise 1e-4 rad) in closed loop, checked on the
// physics, not on numbers of an earlier run:
// * the distance of each forearm's convex hull to the waist's, recomputed from the recorded
//   joint positions by brute force over the hull files (vertex-triangle and edge-edge pairs,
//   exact for disjoint convex polytopes; never through the controller's FCL/GJK code), equals
//   the recorded true distance within 1e-9 m (GJK ends on the exact closest features of two
//   polytopes; measured: 1e-13 m), and
// * with the adaptive gains and the viability formulation stays above delta_min = 6 cm minus
//   1 mm: the controller sees q + N(0, (1e-4 rad)^2) on each of the 7 joints between waist and
//   forearm (WAIST_Y .. ELBOW_P), which moves the forearm's closest point (<= 0.55 m from them)
//   by at most 7 x 1e-4 x 0.55 m = 0.4 mm at 1 sigma each; 1 mm is 2.5 times that;
// * the rows activate (the forearms come within h_d of delta_min), every joint stays within the
//   URDF limits read from the file's text, and no QP fails;
// * the CoM task's recorded error agrees with the CoM recomputed from the URDF's masses.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "mesh_files.hpp"
#include "odilab/analysis/formulation.hpp"
#include "odilab/core/error.hpp"
#include "odilab/plants/simbody_robot_model.hpp"
#include "odilab/studies/scenario.hpp"
#include "odilab/studies/scenario_run.hpp"
#include "scratch.hpp"
#include "study_test_support.hpp"

namespace odilab::studies {
namespace {

using Eigen::Vector3d;
using testing::CaseRun;
using testing::CsvTable;
using testing::read_csv_table;
using testing::run_case;
using testing::Scratch;

const std::filesystem::path kJvrc1 = testing::kSourceDir / "data/robots/jvrc1";
constexpr double kDeltaMin = 0.06;
constexpr double kHd = 0.04;

/// A convex hull file (qhull's output: dimension, counts, points, then triangles "3 i j k"),
/// placed on its link by the URDF's collision origin (a rotation about z only, checked).
struct Hull {
  std::vector<Vector3d> vertices;             // in the link frame, only those used
  std::vector<std::array<int, 3>> triangles;  // into vertices
  std::vector<std::pair<int, int>> edges;     // unique
};

/// The collision origin's yaw of `link`, from the URDF's text.
double collision_yaw(const std::string& link) {
  const std::string xml = testing::read_text(kJvrc1 / "jvrc1.urdf");
  const std::size_t at = xml.find("<link name=\"" + link + "\"");
  const std::size_t collision = xml.find("<collision>", at);
  const std::size_t rpy = xml.find("rpy=\"", collision) + 5;
  double r = 1, p = 1, y = 0;
  std::sscanf(xml.c_str() + rpy, "%lf %lf %lf", &r, &p, &y);  // NOLINT(cert-err34-c)
  EXPECT_EQ(std::abs(r) + std::abs(p), 0.0) << link;
  EXPECT_LT(xml.find("xyz=\"0.0 0.0 0.0\"", rpy), xml.find("</collision>", rpy)) << link;
  return y;
}

Hull read_hull(const std::string& link) {
  std::ifstream in(kJvrc1 / "convex" / (link + "-ch.txt"));
  int dim = 0, np = 0, nf = 0, nr = 0;
  in >> dim >> np >> nf >> nr;
  std::vector<Vector3d> points(static_cast<std::size_t>(np));
  for (Vector3d& p : points) {
    in >> p.x() >> p.y() >> p.z();
  }
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(collision_yaw(link), Vector3d::UnitZ()).matrix();
  Hull h;
  std::map<int, int> used;
  std::set<std::pair<int, int>> edges;
  for (int f = 0; f < nf; ++f) {
    int three = 0;
    std::array<int, 3> t{};
    in >> three >> t[0] >> t[1] >> t[2];
    EXPECT_EQ(three, 3);
    for (int& i : t) {
      const auto [it, fresh] = used.emplace(i, static_cast<int>(h.vertices.size()));
      if (fresh) {
        h.vertices.emplace_back(yaw * points[static_cast<std::size_t>(i)]);
      }
      i = it->second;
    }
    h.triangles.push_back(t);
    for (int e = 0; e < 3; ++e) {
      edges.emplace(std::min(t[e], t[(e + 1) % 3]), std::max(t[e], t[(e + 1) % 3]));
    }
  }
  EXPECT_TRUE(in) << link;
  h.edges.assign(edges.begin(), edges.end());
  return h;
}

/// Distance between the segments pq and rs (clamped closest points of the two lines).
double segment_distance(const Vector3d& p, const Vector3d& q, const Vector3d& r,
                        const Vector3d& s) {
  const Vector3d d1 = q - p, d2 = s - r, w = p - r;
  const double a = d1.dot(d1), e = d2.dot(d2), f = d2.dot(w);
  const double c = d1.dot(w), b = d1.dot(d2);
  const double denom = a * e - b * b;
  double sc = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double tc = (b * sc + f) / e;
  if (tc < 0.0) {
    tc = 0.0;
    sc = std::clamp(-c / a, 0.0, 1.0);
  } else if (tc > 1.0) {
    tc = 1.0;
    sc = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return (w + sc * d1 - tc * d2).norm();
}

/// Distance between disjoint convex polytopes A, B at poses pa, pb: the closest pair is a
/// vertex of one on a face of the other or a point of an edge of each.
double hull_distance(const Hull& A, const Eigen::Isometry3d& pa, const Hull& B,
                     const Eigen::Isometry3d& pb) {
  std::vector<Vector3d> va, vb;
  for (const Vector3d& v : A.vertices) {
    va.push_back(pa * v);
  }
  for (const Vector3d& v : B.vertices) {
    vb.push_back(pb * v);
  }
  double d = std::numeric_limits<double>::infinity();
  const auto vertex_faces = [&d](const std::vector<Vector3d>& points, const Hull& faces,
                                 const std::vector<Vector3d>& corners) {
    for (const Vector3d& p : points) {
      for (const auto& t : faces.triangles) {
        d = std::min(d, odilab::test::point_triangle_distance(p, corners[t[0]], corners[t[1]],
                                                              corners[t[2]]));
      }
    }
  };
  vertex_faces(va, B, vb);
  vertex_faces(vb, A, va);
  for (const auto& [i, j] : A.edges) {
    for (const auto& [k, l] : B.edges) {
      d = std::min(d, segment_distance(va[i], va[j], vb[k], vb[l]));
    }
  }
  return d;
}

/// The model at the recorded configuration of `row`, at rest.
void set_recorded_state(plants::SimbodyRobotModel& model, const CsvTable& csv, std::size_t row) {
  model.set_state(testing::recorded_configuration(model, csv, row),
                  Eigen::VectorXd::Zero(model.nv()));
}

/// Every joint within the URDF limits read from the file's text, at every recorded tick.
void expect_within_urdf_limits(const CsvTable& csv) {
  for (const auto& [joint, bounds] : testing::urdf_joint_limits(kJvrc1 / "jvrc1.urdf")) {
    if (!csv.has("q_" + joint + "_rad")) {
      continue;  // a mimic joint: no coordinate of its own
    }
    const std::size_t c = csv.col("q_" + joint + "_rad");
    for (std::size_t row = 0; row < csv.rows.size(); ++row) {
      const double q = csv.num(row, c);
      EXPECT_GE(q, bounds.first) << joint << " row " << row;
      EXPECT_LE(q, bounds.second) << joint << " row " << row;
    }
  }
}

/// The centre of mass from the URDF's text (each link's mass and inertial origin) placed by the
/// model's link poses: sum m_i p_i / sum m_i, not the model's own centre of mass.
struct LinkMass {
  std::string link;
  double mass;
  Vector3d origin;  // the inertial origin in the link frame
};

std::vector<LinkMass> urdf_masses() {
  const std::string xml = testing::read_text(kJvrc1 / "jvrc1.urdf");
  std::vector<LinkMass> out;
  std::size_t pos = 0;
  while ((pos = xml.find("<link name=\"", pos)) != std::string::npos) {
    const std::size_t name_end = xml.find('"', pos + 12);
    const std::string name = xml.substr(pos + 12, name_end - pos - 12);
    const std::size_t next = xml.find("<link name=\"", name_end);
    const std::size_t inertial = xml.find("<inertial>", pos);
    pos = name_end;
    if (inertial >= next) {
      continue;  // a sensor frame without inertia
    }
    LinkMass m{name, 0, Vector3d::Zero()};
    const std::size_t mass = xml.find("<mass value=\"", inertial) + 13;
    m.mass = std::stod(xml.substr(mass));
    const std::size_t xyz = xml.find("xyz=\"", xml.find("<origin", inertial)) + 5;
    std::sscanf(xml.c_str() + xyz, "%lf %lf %lf", &m.origin.x(), &m.origin.y(),  // NOLINT
                &m.origin.z());
    out.push_back(m);
  }
  return out;
}

Vector3d centre_of_mass(const plants::SimbodyRobotModel& model,
                        const std::vector<LinkMass>& masses) {
  Vector3d sum = Vector3d::Zero();
  double total = 0;
  for (const LinkMass& m : masses) {
    sum += m.mass * (model.frame_pose(model.frame_index(m.link)) * m.origin);
    total += m.mass;
  }
  return sum / total;
}

CaseRun run_shipped(const std::string& scenario, analysis::FormulationKind formulation,
                    const Scratch& dir) {
  std::filesystem::path file;
  ConfigNode document = load_scenario_document(scenario, "test", &file);
  document.erase("comparison");
  apply_setting(document, "formulation", std::string(analysis::to_string(formulation)), "test");
  return run_case(read_scenario(document, file), dir,
                  std::string(analysis::to_string(formulation)));
}

void expect_physics(const CaseRun& r) {
  ASSERT_FALSE(r.csv.ragged);
  ASSERT_EQ(r.csv.rows.size(), 600U);
  EXPECT_EQ(r.qp_failures, 0);
  plants::SimbodyRobotModel model(r.tree);
  const Hull waist = read_hull("PELVIS_S");
  const int waist_frame = model.frame_index("PELVIS_S");
  for (const std::string arm : {"R_ELBOW_P_S", "L_ELBOW_P_S"}) {
    SCOPED_TRACE(arm);
    const Hull forearm = read_hull(arm);
    const int frame = model.frame_index(arm);
    const std::size_t recorded = r.csv.col(std::string("collision_")
                                               .append(arm)
                                               .append("_")
                                               .append(arm)
                                               .append(".0-PELVIS_S.0_h_true_m"));
    double smallest = std::numeric_limits<double>::infinity();
    long near_ticks = 0;
    for (std::size_t row = 0; row < r.csv.rows.size(); ++row) {
      const double h = r.csv.num(row, recorded);
      if (h > kHd && row % 20 != 0) {
        continue;  // far from the bound: every 20th tick is enough
      }
      near_ticks += h <= kHd ? 1 : 0;
      set_recorded_state(model, r.csv, row);
      const double d =
          hull_distance(forearm, model.frame_pose(frame), waist, model.frame_pose(waist_frame));
      ASSERT_NEAR(d - kDeltaMin, h, 1e-9) << "row " << row;
      smallest = std::min(smallest, d);
    }
    EXPECT_GT(near_ticks, 0) << "the row never came within h_d of delta_min";
    EXPECT_GE(smallest, kDeltaMin - 1e-3);
    EXPECT_LT(smallest, kDeltaMin + 0.01);  // it was stopped close to the bound
  }
  expect_within_urdf_limits(r.csv);
  // The CoM task's recorded error |c* - c| (c* = the CoM at t = 0) against the CoM recomputed
  // from the URDF's masses at the recorded q; the task sees the measured (noisy) q, so within
  // 0.1 mm: 1e-4 rad on the joints moves the CoM of the 62.4 kg robot by about 1e-5 m (the
  // largest difference measured).
  const std::vector<LinkMass> masses = urdf_masses();
  ASSERT_EQ(masses.size(), 45U);
  set_recorded_state(model, r.csv, 0);
  const Vector3d c0 = centre_of_mass(model, masses);
  const std::size_t com_error = r.csv.col("com_error_m");
  for (std::size_t row = 0; row < r.csv.rows.size(); row += 25) {
    set_recorded_state(model, r.csv, row);
    EXPECT_NEAR((centre_of_mass(model, masses) - c0).norm(), r.csv.num(row, com_error), 1e-4)
        << "row " << row;
  }
}

TEST(Jvrc1Collision, AdaptiveGainsStopBothForearmsAtDeltaMinFromTheWaist) {
  const Scratch dir;
  expect_physics(run_shipped("jvrc1_collision", analysis::FormulationKind::kAdaptiveOdi, dir));
}

TEST(Jvrc1Collision, ViabilityStopsBothForearmsAtDeltaMinFromTheWaist) {
  const Scratch dir;
  expect_physics(run_shipped("jvrc1_collision", analysis::FormulationKind::kViability, dir));
}

/// delta_min(t) of jvrc1_moving_bound, written out here from its knots [s, m]: 9 cm until 1 s,
/// linear to 4 cm at 2 s, held until 2.5 s, linear to 8 cm at 3 s, held.
double moving_delta_min(double t) {
  const double knots[][2] = {{0, 0.09}, {1, 0.09}, {2, 0.04}, {2.5, 0.04}, {3, 0.08}};
  if (t >= 3) {
    return 0.08;
  }
  for (int i = 0; i < 4; ++i) {
    if (t < knots[i + 1][0]) {
      const double s = (t - knots[i][0]) / (knots[i + 1][0] - knots[i][0]);
      return knots[i][1] + s * (knots[i + 1][1] - knots[i][1]);
    }
  }
  return 0.08;
}

// Item 2 (Fig. 6): the bound starts violated (the forearms start 61 mm from the waist, the
// bound is 9 cm), moves, and is always above the 4.7 mm the shoulder targets alone would reach
// (measured once at the target posture). The adaptive gains recover and follow without a failed
// QP; at the end of each plateau (2.5 s at 4 cm, 4 s at 8 cm) the distance, recomputed from the
// recorded q by brute force, has converged onto delta_min within 1.5 mm (the 1 mm of the
// encoder noise, as above, plus the convergence left in 0.5 s of a plateau).
TEST(Jvrc1MovingBound, AdaptiveGainsRecoverFromAViolatedStartAndFollowTheBound) {
  const Scratch dir;
  const CaseRun r = run_shipped("jvrc1_moving_bound", analysis::FormulationKind::kAdaptiveOdi, dir);
  ASSERT_FALSE(r.csv.ragged);
  ASSERT_EQ(r.csv.rows.size(), 800U);
  EXPECT_EQ(r.qp_failures, 0);
  plants::SimbodyRobotModel model(r.tree);
  const Hull waist = read_hull("PELVIS_S");
  const int waist_frame = model.frame_index("PELVIS_S");
  const std::size_t t_col = r.csv.col("t_s");
  for (const std::string arm : {"R_ELBOW_P_S", "L_ELBOW_P_S"}) {
    SCOPED_TRACE(arm);
    const Hull forearm = read_hull(arm);
    const int frame = model.frame_index(arm);
    const auto distance = [&](std::size_t row) {
      set_recorded_state(model, r.csv, row);
      return hull_distance(forearm, model.frame_pose(frame), waist, model.frame_pose(waist_frame));
    };
    EXPECT_LT(distance(0), moving_delta_min(0.0) - 0.02) << "the bound does not start violated";
    for (const std::size_t row : {std::size_t{499}, r.csv.rows.size() - 1}) {
      const double t = r.csv.num(row, t_col);
      EXPECT_NEAR(distance(row), moving_delta_min(t), 1.5e-3) << "t = " << t;
    }
  }
  expect_within_urdf_limits(r.csv);
}

}  // namespace
}  // namespace odilab::studies
