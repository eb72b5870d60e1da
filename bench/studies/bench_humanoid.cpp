// A standing humanoid on one core (issue 16, item 5): JVRC-1 on unilateral compliant feet with
// ankle bushings under its joint position servo, as data/scenarios/jvrc1_standing.yaml describes
// it, for `t_end` = 1 s per iteration (the file's 10 s take minutes per iteration at today's
// speed; the first 50 ms hold the landing of the higher foot).
//   * jvrc1_standing_controller: the 200 Hz task-space QP controller (CoM and posture tasks,
//     joint limits, CoM in the support polygon, friction cones), the counters of
//     study_counters.hpp: `rtf`, the split per tick (model, QP build, QP solve, integration,
//     recording), the controller's median and largest time per tick, right-hand sides per tick.
//   * jvrc1_standing_plant: the same plant alone, its servo holding the initial posture: `rtf`
//     and `rhs_per_tick`.
//   * jvrc1_welded_controller: the same study on welded feet, without the ankle bushings, for the
//     cost of the contact model.
//   taskset -c 1 build/bin/bench_humanoid

#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>

#include "odilab/plants/multibody_plant.hpp"
#include "odilab/studies/scenario.hpp"
#include "odilab/studies/scenario_run.hpp"
#include "study_counters.hpp"

namespace {

namespace plants = odilab::plants;
namespace studies = odilab::studies;

constexpr const char* kTimeEnd = "1";

studies::Scenario standing(bool welded) {
  std::filesystem::path file;
  studies::ConfigNode document =
      studies::load_scenario_document("jvrc1_standing", "scenario", &file);
  studies::apply_setting(document, "t_end", kTimeEnd, "t_end");
  if (welded) {
    studies::apply_setting(document, "contacts.model", "weld", "contacts.model");
    studies::apply_setting(document, "contacts.ankle_flexibility", "0", "ankle_flexibility");
  }
  return studies::read_scenario(document, file);
}

void with_controller(benchmark::State& state, bool welded) {
  odilab::bench::run_study_benchmark(state, standing(welded));
}

void plant_alone(benchmark::State& state) {
  const studies::Scenario scenario = standing(false);
  // The study's own plant options and initial state (the robot placed on the ground).
  const studies::ScenarioRun study(scenario);
  const plants::PlantOptions& options = study.simulation().settings().plant;
  const Eigen::VectorXd q0 = study.simulation().plant().q();
  plants::MultibodyPlant plant(scenario.tree, options);
  const long ticks = std::lround(scenario.t_end() / options.dt_s);
  double rhs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    plant.reset(q0, Eigen::VectorXd::Zero(plant.nv()));
    Eigen::VectorXd q_star(static_cast<Eigen::Index>(plant.joints().size()));
    for (std::size_t j = 0; j < plant.joints().size(); ++j) {
      q_star[static_cast<Eigen::Index>(j)] = q0[plant.joints()[j].q_index];
    }
    const Eigen::VectorXd v_star = Eigen::VectorXd::Zero(q_star.size());
    state.ResumeTiming();
    for (long k = 0; k < ticks; ++k) {
      if (plant.step(q_star, v_star) != plants::StepStatus::kOk) {
        state.SkipWithError(plant.message().c_str());
        return;
      }
    }
    rhs += static_cast<double>(plant.total_counters().rhs_evals);
  }
  state.counters["rtf"] =
      benchmark::Counter(scenario.t_end(), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["rhs_per_tick"] = rhs / static_cast<double>(ticks * state.iterations());
}

}  // namespace

BENCHMARK_CAPTURE(with_controller, jvrc1_standing_controller, false)
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK(plant_alone)->Name("jvrc1_standing_plant")->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(with_controller, jvrc1_welded_controller, true)
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
