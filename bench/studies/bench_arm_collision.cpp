// The arm_collision study in closed loop on one core: real-time factor (simulated seconds per
// wall second, counter `rtf`; target >= 20 for the 7-joint arm) of one 3 s run at 200 Hz
// (600 ticks: joint sensors, the task-space QP controller, the Simbody plant, the truth
// evaluation of every constraint row for the metrics; no files), and the per-tick split of
// the wall time (`model_us`, `qp_build_us`, `qp_solve_us`, `integration_us`, `recording_us`),
// the controller's time per tick (model + QP build + QP solve; `controller_median_us`,
// `controller_max_us`, against the 5 ms budget) and the plant's right-hand sides per tick.
// Each case is built outside the timed region from the shipped scenario files
// (arm_collision.yaml for odilab's arm7, arm_collision_iiwa14.yaml for the KUKA iiwa14), position
// servo (the scenarios' own) and torque servo, adaptive formulation without noise.
//   taskset -c 1 build/bin/bench_arm_collision

#include <benchmark/benchmark.h>

#include <filesystem>

#include "odilab/studies/scenario.hpp"
#include "odilab/studies/scenario_run.hpp"
#include "study_counters.hpp"

namespace {

namespace studies = odilab::studies;

void arm_collision(benchmark::State& state, const char* scenario, const char* servo,
                   const char* formulation) {
  std::filesystem::path file;
  studies::ConfigNode document = studies::load_scenario_document(scenario, "scenario", &file);
  document.erase("comparison");
  studies::apply_setting(document, "plant.servo", servo, "servo");
  studies::apply_setting(document, "formulation", formulation, "formulation");
  const studies::Scenario scenario_read = studies::read_scenario(document, file);
  odilab::bench::run_study_benchmark(state, scenario_read);
}

}  // namespace

BENCHMARK_CAPTURE(arm_collision, arm7_position, "arm_collision", "position", "adaptive")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(arm_collision, arm7_torque, "arm_collision", "torque", "adaptive")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(arm_collision, iiwa14_position, "arm_collision_iiwa14", "position", "adaptive")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(arm_collision, iiwa14_torque, "arm_collision_iiwa14", "torque", "adaptive")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(arm_collision, arm7_position_damper, "arm_collision", "position", "damper")
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
