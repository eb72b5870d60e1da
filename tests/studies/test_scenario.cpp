// Scenario files: the reader's rules (every error located at its file and line, unknown keys
// naming their section or the nearest key, names the robot lacks naming its nearest ones), the
// keys of --set and --compare, the comparison's cases, the presets of the data folder, the
// schema document, the schedules, and timed events checked on the physics they change.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "odilab/core/error.hpp"
#include "odilab/studies/config_node.hpp"
#include "odilab/studies/robot_preset.hpp"
#include "odilab/studies/scenario.hpp"
#include "odilab/studies/scenario_run.hpp"
#include "odilab/studies/scenario_schema.hpp"
#include "odilab/studies/vector_schedule.hpp"
#include "scratch.hpp"
#include "study_test_support.hpp"

namespace odilab::studies {
namespace {

namespace fs = std::filesystem;

const fs::path kHere = testing::kSourceDir / "tests/studies/scenario.yaml";

/// The message of the InvalidInput f() throws ("" when it does not).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const core::InvalidInput& e) {
    return e.what();
  }
  return "";
}

/// A small arm7 scenario; `extra` is appended (YAML text).
std::string arm_text(const std::string& extra = "") {
  return "robot: arm7\n"                                                                 // 1
         "t_end: 0.5\n"                                                                  // 2
         "obstacles:\n"                                                                  // 3
         "  - {shape: sphere, name: ball, radius: 0.07, position: [0.45, 0, 0.33]}\n"    // 4
         "tasks:\n"                                                                      // 5
         "  - {type: frame_position, name: ee, frame: tool0, target: [0.3, 0, 0.15]}\n"  // 6
         "  - {type: posture, weight: 0.01}\n"                                           // 7
         "constraints:\n"                                                                // 8
         "  - {type: collision, links: [link6, link7], with: ball, delta_min: 0.06}\n"   // 9
         "  - {type: joint_position, margin: 0.01}\n" +                                  // 10
         extra;
}

Scenario read_text(const std::string& text) {
  return read_scenario(parse_yaml(text, "s.yaml"), kHere);
}

std::string read_error(const std::string& text) {
  return error_of([&] { (void)read_text(text); });
}

// The cases of a sweep share their robot through a RobotCache: a case that differs in anything
// but the robot's keys takes the tree read for an earlier one (the same tree as read afresh);
// another robot, another base or a --set robot (relative to the working folder) is read anew.
TEST(ScenarioReader, ARobotCacheLoadsEachRobotOnceAndKeepsRobotsApart) {
  const RobotCache robots;
  const auto read = [&](const std::string& text) {
    return read_scenario(parse_yaml(text, "s.yaml"), kHere, &robots);
  };
  const Scenario a = read(arm_text());
  const Scenario b = read(arm_text("formulation: cbf\n"));
  EXPECT_EQ(robots.size(), 1U);
  const Scenario fresh = read_text(arm_text("formulation: cbf\n"));
  ASSERT_EQ(b.tree.bodies.size(), fresh.tree.bodies.size());
  for (std::size_t i = 0; i < b.tree.bodies.size(); ++i) {
    EXPECT_EQ(b.tree.bodies[i].name, fresh.tree.bodies[i].name);
    EXPECT_EQ(b.tree.bodies[i].inertial.mass_kg, fresh.tree.bodies[i].inertial.mass_kg);
  }
  EXPECT_EQ(b.robot.urdf, fresh.robot.urdf);
  EXPECT_EQ(b.urdf_warnings, fresh.urdf_warnings);
  EXPECT_EQ(b.formulations.kind(), analysis::FormulationKind::kExponentialCbf);

  const Scenario floating = read(arm_text("base: floating\ncontacts: {feet: [link7]}\n"));
  EXPECT_TRUE(floating.tree.floating_base);
  EXPECT_FALSE(a.tree.floating_base);
  EXPECT_EQ(robots.size(), 2U);
  ConfigNode other = parse_yaml(
      "robot: iiwa14\nt_end: 0.5\ntasks:\n  - {type: posture, weight: 0.01}\n", "s.yaml");
  const Scenario iiwa = read_scenario(other, kHere, &robots);
  EXPECT_EQ(robots.size(), 3U);
  EXPECT_EQ(iiwa.robot.name, "iiwa14");
  EXPECT_EQ(iiwa.tree.nv, 7);
}

TEST(ScenarioReader, ReadsTheSectionsWithTheirDefaults) {
  const Scenario s = read_text(arm_text());
  EXPECT_EQ(s.name, "scenario");  // the file's stem
  EXPECT_EQ(s.robot.name, "arm7");
  EXPECT_FALSE(s.floating_base());
  EXPECT_EQ(s.dt(), 0.005);
  EXPECT_EQ(s.t_end(), 0.5);
  ASSERT_EQ(s.tasks.size(), 2U);
  EXPECT_EQ(s.tasks[1].name, "posture");  // default name: the type
  EXPECT_EQ(s.tasks[1].values.number("stiffness"), 10.0);
  ASSERT_EQ(s.constraints.size(), 2U);
  EXPECT_EQ(s.constraints[0].name, "collision");
  EXPECT_EQ(s.constraints[0].group, "collision");
  EXPECT_EQ(analysis::kind_of(s.constraints[0].formulation),
            analysis::FormulationKind::kAdaptiveOdi);
  EXPECT_EQ(s.plant.text("integrator"), "cvode-bdf");
  EXPECT_EQ(s.sensor.integer("delay"), 0U);
  EXPECT_EQ(s.plant.where("rtol"), "s.yaml:1");  // a default is located at its map
}

TEST(ScenarioReader, ConstraintFormulations) {
  const Scenario s = read_text(
      "robot: arm7\n"
      "formulation: cbf\n"
      "formulations:\n"
      "  cbf: {p1: 7, h_d: 0.03}\n"
      "  velocity-odi: {gamma: 25}\n"
      "  damper: {alpha: 3}\n"
      "obstacles:\n"
      "  - {shape: sphere, name: ball, radius: 0.07, position: [0.45, 0, 0.33]}\n"
      "constraints:\n"
      "  - {type: collision, links: [link7], with: ball}\n"
      "  - {type: relative_velocity, links: [link7], with: ball}\n"
      "  - {type: collision, name: own, links: [link5], with: ball, "
      "formulation: {type: damper, h_i: 0.02}}\n");
  ASSERT_EQ(s.constraints.size(), 3U);
  const auto& cbf = std::get<analysis::ExponentialCbfParameters>(s.constraints[0].formulation);
  EXPECT_EQ(cbf.p1, 7.0);
  EXPECT_EQ(cbf.h_d, 0.03);
  EXPECT_EQ(std::get<analysis::VelocityOdiParameters>(s.constraints[1].formulation).gamma, 25.0);
  const auto& own = std::get<analysis::VelocityDamperParameters>(s.constraints[2].formulation);
  EXPECT_EQ(own.alpha, 3.0);  // from formulations.damper
  EXPECT_EQ(own.h_i, 0.02);   // the constraint's own
  EXPECT_EQ(own.dt, 0.005);   // the scenario's period
}

TEST(ScenarioReader, EveryErrorNamesItsFileLineKeyAndWhatIsAllowed) {
  // An unknown key names its section and where the key belongs.
  EXPECT_EQ(
      read_error(arm_text("plant:\n  rtol: 1e-4\n  xi: 1.2\n"))
          .rfind("s.yaml:13: unknown key 'xi' in plant; it is a key of formulations.adaptive (", 0),
      0U);
  // A misspelt key gets the nearest one.
  EXPECT_NE(
      read_error(arm_text("sensor:\n  noise_sigm: 1e-4\n"))
          .find("s.yaml:12: unknown key 'noise_sigm' in sensor (did you mean 'noise_sigma'?)"),
      std::string::npos);
  // A wrong type or range: file, line, key, value as written, allowed range with its unit.
  EXPECT_EQ(read_error(arm_text("dt: 5ms\n")),
            "s.yaml:11: invalid dt = 5ms: allowed a number in [1e-06, 1] s");
  EXPECT_EQ(read_error(arm_text("sensor: {delay: 2.5}\n")),
            "s.yaml:11: invalid sensor.delay = 2.5: allowed a whole number in [0, 100000]");
  EXPECT_EQ(read_error(arm_text("sensor: {velocity: fast}\n")),
            "s.yaml:11: invalid sensor.velocity = fast: allowed one of fd (finite difference of "
            "the measured position), exact (the true velocity)");
  // Names the robot lacks: the robot's nearest ones.
  EXPECT_EQ(read_error(arm_text("initial_state:\n  q: {joint22: 0.1}\n")),
            "s.yaml:12: invalid initial_state.q = joint22: allowed a moving joint of arm7 "
            "(nearest: joint2, joint1, joint3)");
  EXPECT_NE(read_error("robot: arm7\ntasks:\n  - {type: frame_position, frame: tol0}\n")
                .find("s.yaml:3: invalid tasks.frame_position.frame = tol0: allowed a frame of "
                      "arm7 (nearest: tool0"),
            std::string::npos);
  // A required key missing, a type unknown, a list where a map is due.
  EXPECT_NE(read_error("t_end: 1\n").find("s.yaml:1: invalid robot = missing"), std::string::npos);
  EXPECT_NE(read_error(arm_text("events:\n  - {action: explode, at: 1}\n"))
                .find("invalid events.action = explode"),
            std::string::npos);
  EXPECT_EQ(read_error(arm_text("plant: [1]\n")),
            "s.yaml:11: invalid plant = a list: allowed a map of the keys of plant");
  // The robot: a preset near the name given.
  EXPECT_NE(read_error("robot: arm8\n").find("did you mean 'arm7'?"), std::string::npos);
}

TEST(ScenarioReader, YamlErrorsAreLocated) {
  EXPECT_EQ(error_of([] { (void)parse_yaml("robot: arm7\nrobot: iiwa14\n", "d.yaml"); }),
            "d.yaml:2: key 'robot' given twice in a map (also at d.yaml:1)");
  EXPECT_NE(
      error_of([] { (void)parse_yaml("robot: [arm7\n", "d.yaml"); }).find("not well-formed YAML"),
      std::string::npos);
  EXPECT_NE(error_of([] {
              (void)parse_yaml("- a\n- b\n", "d.yaml");
            }).find("a document that is a map of keys"),
            std::string::npos);
}

TEST(ScenarioKeys, BareKeysNameTheOnePlaceThatHasThem) {
  const ConfigNode d = parse_yaml(arm_text(), "s.yaml");
  EXPECT_EQ(resolve_key(d, "noise_sigma", "--set").dotted, "sensor.noise_sigma");
  EXPECT_EQ(resolve_key(d, "rtol", "--set").dotted, "plant.rtol");
  EXPECT_EQ(resolve_key(d, "t-end", "--set").dotted, "t_end");
  EXPECT_EQ(resolve_key(d, "xi", "--set").dotted, "formulations.adaptive.xi");
  EXPECT_EQ(resolve_key(d, "delta_min", "--set").dotted, "constraints.collision.delta_min");
  EXPECT_EQ(resolve_key(d, "margin", "--set").dotted, "constraints.joint_position.margin");
  EXPECT_EQ(resolve_key(d, "tasks.ee.target", "--set").path,
            (std::vector<std::string>{"tasks", "#0", "target"}));
  // A key of a formulation the file does not use names the formulation.
  EXPECT_EQ(error_of([&] { (void)resolve_key(d, "alpha", "--set alpha"); }),
            "--set alpha: alpha is not a parameter of adaptive, the formulation in use (it is one "
            "of damper; the keys of adaptive: xi, h_d, phi_p, phi_v, kv_min, kv_max, "
            "allow_underdamped, sampled_gains, reactivation, h_band, filter_window; or write "
            "formulations.damper.alpha)");
  // A key in several places must be written out.
  EXPECT_NE(error_of([&] {
              (void)resolve_key(d, "stiffness", "--set stiffness");
            }).find("stiffness names several places (contacts.stiffness, tasks.ee.stiffness"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              (void)resolve_key(d, "constraints.nope.margin", "--set");
            }).find("collision, joint_position"),
            std::string::npos);
}

TEST(ScenarioKeys, SettingsEditTheDocumentAndAreLocatedAtTheirOption) {
  ConfigNode d = parse_yaml(arm_text(), "s.yaml");
  apply_setting(d, "noise_sigma", "1e-4", "--set noise_sigma");
  apply_setting(d, "tasks.ee.target", "0.3,0.1,0.2", "--set tasks.ee.target");
  apply_setting(d, "constraints.collision.formulation", "cbf", "--set f");
  apply_setting(d, "constraints.collision.formulation.p1", "4", "--set p1");
  apply_setting(d, "initial_state.q.joint2", "0.3", "--set q");
  const Scenario s = read_scenario(d, kHere);
  EXPECT_EQ(s.sensor.number("noise_sigma"), 1e-4);
  EXPECT_EQ(s.sensor.where("noise_sigma"), "--set noise_sigma");
  EXPECT_EQ(s.tasks[0].values.text("target"), "0.3,0.1,0.2");
  const auto& cbf = std::get<analysis::ExponentialCbfParameters>(s.constraints[0].formulation);
  EXPECT_EQ(cbf.p1, 4.0);
  EXPECT_EQ(s.initial_state.text("q"), "joint2=0.3");
  apply_setting(d, "sensor.noise_sigma", "-1", "--set noise_sigma");
  EXPECT_EQ(error_of([&] { (void)read_scenario(d, kHere); }),
            "--set noise_sigma: invalid sensor.noise_sigma = -1: allowed a number >= 0 m or rad");
}

TEST(ScenarioCases, TheProductInOrderWithLabelsAndFolders) {
  const ConfigNode d = parse_yaml(arm_text("comparison:\n  formulation: [all]\n"), "s.yaml");
  std::vector<CompareAxis> axes = document_axes(d);
  axes.push_back(parse_compare_axis("noise_sigma=0,1e-4"));
  const std::vector<ScenarioCase> cases = expand_cases(d, kHere, axes);
  ASSERT_EQ(cases.size(), 8U);
  EXPECT_EQ(cases[0].label, "adaptive noise_sigma=0");
  EXPECT_EQ(cases[1].label, "adaptive noise_sigma=1e-4");
  EXPECT_EQ(cases[7].label, "cbf noise_sigma=1e-4");
  EXPECT_EQ(cases[7].folder, "cbf__noise_sigma_1e-4");
  EXPECT_EQ(analysis::kind_of(cases[2].scenario.constraints[0].formulation),
            analysis::FormulationKind::kVelocityDamper);
  EXPECT_EQ(cases[3].scenario.sensor.number("noise_sigma"), 1e-4);
  // One case without axes, in the folder itself.
  const std::vector<ScenarioCase> one = expand_cases(parse_yaml(arm_text(), "s.yaml"), kHere, {});
  ASSERT_EQ(one.size(), 1U);
  EXPECT_EQ(one[0].folder, ".");
}

TEST(ScenarioCases, AKeyOfAFormulationNoConstraintUsesIsAnError) {
  const ConfigNode d = parse_yaml(arm_text(), "s.yaml");
  // Identical cases would follow: the error names the formulation in use.
  EXPECT_NE(error_of([&] {
              (void)expand_cases(d, kHere, {parse_compare_axis("formulations.cbf.p1=1,2")});
            }).find("no constraint of case 'formulations.cbf.p1=1' uses cbf (they use adaptive)"),
            std::string::npos);
  // The formulation axis is applied first, so xi resolves in each case's own formulation.
  EXPECT_NE(error_of([&] {
              (void)expand_cases(d, kHere,
                                 {parse_compare_axis("xi=1,2"),
                                  parse_compare_axis("formulation=adaptive,damper")});
            }).find("xi is not a parameter of damper"),
            std::string::npos);
  EXPECT_NE(error_of([] { (void)parse_compare_axis("xi"); }).find("KEY=V1,V2"), std::string::npos);
}

TEST(ScenarioSchema, DocsScenariosIsTheGeneratedSchema) {
  std::ifstream in(testing::kSourceDir / "docs/scenarios.md");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), scenario_schema_markdown())
      << "docs/scenarios.md is out of date: build/bin/odilab study --schema > docs/scenarios.md";
}

TEST(ScenarioSchema, EveryExampleReadsAgainstItsSchema) {
  const ScenarioSchema& schema = scenario_schema();
  std::size_t examples = 0;
  for (const ListSchema* list :
       {&schema.obstacles, &schema.tasks, &schema.constraints, &schema.events}) {
    for (const ItemType& type : list->types) {
      SCOPED_TRACE(list->name + " " + type.type);
      const ConfigNode doc = parse_yaml(
          list->name + ":\n" +
              [&] {
                std::string indented;
                std::istringstream lines(type.example);
                std::string line;
                while (std::getline(lines, line)) {
                  indented += "  " + line + "\n";
                }
                return indented;
              }(),
          "example");
      const ConfigNode& item = doc.find(list->name)->items.at(0);
      EXPECT_EQ(item.find(list->type_key)->scalar, type.type);
      EXPECT_EQ(error_of([&] { (void)read_map(item, list->item_schema(type), list->name); }), "");
      ++examples;
    }
  }
  EXPECT_EQ(schema.constraints.types.size(), 7U);  // the seven classes of the controller
  EXPECT_EQ(examples, 19U);
}

TEST(RobotPresets, EveryShippedPresetReadsAndNamesWhatItsRobotHas) {
  const std::vector<fs::path> files = preset_files();
  ASSERT_GE(files.size(), 5U);
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    const RobotPreset p = read_robot_preset(file, "preset");
    const std::string urdf = testing::read_text(p.urdf);
    // Every joint and foot named is in the URDF's text (read without odilab's loader).
    for (const auto& [joint, value] : p.q0) {
      EXPECT_NE(urdf.find("<joint name=\"" + joint + "\""), std::string::npos) << joint;
    }
    for (const Foot& f : p.feet) {
      EXPECT_NE(urdf.find("<link name=\"" + f.frame + "\""), std::string::npos) << f.frame;
      EXPECT_LT(f.sole.x_min, f.sole.x_max);
    }
    if (!p.end_effector.empty()) {
      EXPECT_NE(urdf.find("<link name=\"" + p.end_effector + "\""), std::string::npos);
    }
  }
  const RobotPreset jvrc = find_robot("jvrc1", ".", "robot");
  EXPECT_TRUE(jvrc.floating_base);
  EXPECT_EQ(jvrc.feet.size(), 2U);
  EXPECT_NEAR(jvrc.base_position.z(), 0.8275, 1e-12);
  EXPECT_FALSE(jvrc.collision_hulls.empty());
}

TEST(Schedules, VectorKnotsInterpolateLinearlyInEachEntry) {
  const VectorSchedule s = VectorSchedule::parse("1:0,0,1;3:2,-4,1", 3, "target");
  EXPECT_EQ(s.at(0.0), Eigen::Vector3d(0, 0, 1));  // before the first knot: its value
  EXPECT_EQ(s.at(2.0), Eigen::Vector3d(1, -2, 1));
  EXPECT_EQ(s.at(5.0), Eigen::Vector3d(2, -4, 1));
  EXPECT_EQ(s.rate(2.0), Eigen::Vector3d(1, -2, 0));
  EXPECT_EQ(s.rate(4.0), Eigen::Vector3d::Zero());
  EXPECT_EQ(VectorSchedule::parse(s.to_text(), 3, "t").to_text(), s.to_text());
  for (const char* bad : {"1,2", "1:0,0,1;1:0,0,2", "0:1,2,3;1:1,2", "", "a,b,c"}) {
    EXPECT_NE(error_of([&] { (void)VectorSchedule::parse(bad, 3, "target"); }), "") << bad;
  }
}

TEST(ConvexHull2d, CounterClockwiseWithoutInteriorOrCollinearPoints) {
  const std::vector<Eigen::Vector2d> hull =
      convex_hull_2d({{0, 0}, {2, 0}, {1, 0}, {2, 2}, {0, 2}, {1, 1}, {0.5, 1.5}, {2, 1}});
  ASSERT_EQ(hull.size(), 4U);
  EXPECT_EQ(hull[0], Eigen::Vector2d(0, 0));
  EXPECT_EQ(hull[1], Eigen::Vector2d(2, 0));
  EXPECT_EQ(hull[2], Eigen::Vector2d(2, 2));
  EXPECT_EQ(hull[3], Eigen::Vector2d(0, 2));
}

TEST(ShippedScenarios, EveryOneReadsAndBuilds) {
  const std::vector<ShippedScenario> shipped = shipped_scenarios();
  ASSERT_GE(shipped.size(), 4U);
  for (const ShippedScenario& s : shipped) {
    SCOPED_TRACE(s.name);
    EXPECT_FALSE(s.description.empty());
    fs::path file;
    const ConfigNode d = load_scenario_document(s.name, "scenario", &file);
    const std::vector<ScenarioCase> cases = expand_cases(d, file, document_axes(d));
    for (const ScenarioCase& c : cases) {
      const ScenarioRun run(c.scenario);
      EXPECT_GT(run.simulation().ticks(), 0);
    }
  }
}

/// The smallest distance of link6 and link7 to the ball over the ticks [from, to) of a run's
/// CSV, recomputed from the joint positions (closed-form sphere distances).
double ball_distance(const testing::CsvTable& csv, std::size_t from, std::size_t to) {
  testing::CsvTable part;
  part.header = csv.header;
  part.rows.assign(csv.rows.begin() + static_cast<std::ptrdiff_t>(from),
                   csv.rows.begin() + static_cast<std::ptrdiff_t>(to));
  return testing::min_sphere_distance(part, testing::kArm7, {"link6", "link7"},
                                      Eigen::Vector3d(0.45, 0, 0.33), 0.07);
}

TEST(ScenarioEvents, DisablingTheCollisionLetsTheArmThroughAndSetBoundMovesTheStop) {
  // Without events the wrist stops at delta_min = 6 cm; the same target with the collision
  // constraint disabled at 1 s lets it go on; a bound raised to 10 cm at 1 s holds it further.
  const testing::Scratch dir;
  const auto run = [&](const std::string& events, const std::string& name) {
    ConfigNode d = parse_yaml(arm_text(events), "s.yaml");
    apply_setting(d, "t_end", "3", "test");
    ScenarioRun r(read_scenario(d, kHere));
    SimulationRunOptions options;
    options.out_dir = dir / name;
    EXPECT_EQ(r.run(options).ticks_done, 600);
    return testing::read_csv_table(dir / name / "simulation.csv");
  };
  const testing::CsvTable plain = run("", "plain");
  const testing::CsvTable off =
      run("events:\n  - {action: disable, at: 1.0, constraint: collision}\n", "off");
  const testing::CsvTable raised = run(
      "events:\n  - {action: set_bound, at: 1.0, constraint: collision, bound: 0.1}\n", "raised");
  const double stop = ball_distance(plain, 0, 600);
  EXPECT_GE(stop, 0.06 - 1e-4);
  EXPECT_LT(stop, 0.07);
  EXPECT_LT(ball_distance(off, 300, 600), stop - 0.01);
  // Before the event the runs are the same tick for tick (wall times aside).
  for (std::size_t c = 0; c < plain.header.size(); ++c) {
    if (plain.header[c].find("time_s") == std::string::npos) {
      EXPECT_EQ(off.rows[199][c], plain.rows[199][c]) << plain.header[c];
    }
  }
  // The raised bound: the distance ends at or above it (within the ODI's approach).
  EXPECT_GE(ball_distance(raised, 500, 600), 0.1 - 2e-3);
}

TEST(ScenarioEvents, SetTargetMovesTheTaskTarget) {
  // The end effector follows a target moved by an event: its final true position is near the
  // new target (no constraint acts; the posture task leaves about 1 cm). tool0 starts at
  // (0.489, 0, 0.725) (robot-info --frames).
  const testing::Scratch dir;
  ConfigNode d = parse_yaml(
      "robot: arm7\nt_end: 4\n"
      "tasks:\n"
      "  - {type: frame_position, name: ee, frame: tool0, target: [0.45, 0.1, 0.65], stiffness: "
      "9}\n"
      "  - {type: posture, weight: 0.01}\n"
      "events:\n"
      "  - {action: set_target, at: 2.0, task: ee, target: [0.45, -0.1, 0.65]}\n",
      "s.yaml");
  ScenarioRun r(read_scenario(d, kHere));
  SimulationRunOptions options;
  options.out_dir = dir / "ev";
  ASSERT_EQ(r.run(options).ticks_done, 800);
  const CaseReport report = r.report("ev");
  EXPECT_LT(report.tasks.front().final_error, 0.02);
  const testing::CsvTable csv = testing::read_csv_table(dir / "ev" / "simulation.csv");
  // At 2 s the error jumps by the 0.2 m the target moved.
  EXPECT_LT(csv.num(399, csv.col("ee_error_m")), 0.02);
  EXPECT_GT(csv.num(401, csv.col("ee_error_m")), 0.18);
}

}  // namespace
}  // namespace odilab::studies
