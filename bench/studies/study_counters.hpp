#pragma once

// A closed-loop study benchmark (bench_arm_collision, bench_humanoid): runs a scenario once per
// iteration (its construction untimed) and reports the real-time factor, the per-tick split of
// the wall time, the controller's time per tick and the plant's right-hand sides per tick.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "odilab/studies/scenario_run.hpp"
#include "odilab/studies/simulation.hpp"

namespace odilab::bench {

class StudyCounters {
 public:
  /// Adds one finished run.
  void add(const studies::Simulation& sim, long ticks_done) {
    const auto& w = sim.wall_times();
    ticks_ += ticks_done;
    model_ += w.model_s;
    build_ += w.build_s;
    solve_ += w.solve_s;
    integration_ += w.integration_s;
    recording_ += w.recording_s;
    rhs_ += static_cast<double>(sim.plant().total_counters().rhs_evals);
    std::vector<double> times = sim.controller_times();
    std::sort(times.begin(), times.end());
    median_ += times[times.size() / 2];
    maximum_ = std::max(maximum_, times.back());
    ++runs_;
  }

  /// `rtf` (simulated seconds per wall second, from `t_end_s` per iteration), `model_us`,
  /// `qp_build_us`, `qp_solve_us`, `integration_us`, `recording_us` (per tick),
  /// `controller_median_us`, `controller_max_us` and `rhs_per_tick`.
  void report(benchmark::State& state, double t_end_s) const {
    const double n = static_cast<double>(ticks_);
    state.counters["rtf"] =
        benchmark::Counter(t_end_s, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["model_us"] = 1e6 * model_ / n;
    state.counters["qp_build_us"] = 1e6 * build_ / n;
    state.counters["qp_solve_us"] = 1e6 * solve_ / n;
    state.counters["integration_us"] = 1e6 * integration_ / n;
    state.counters["recording_us"] = 1e6 * recording_ / n;
    state.counters["controller_median_us"] = 1e6 * median_ / static_cast<double>(runs_);
    state.counters["controller_max_us"] = 1e6 * maximum_;
    state.counters["rhs_per_tick"] = rhs_ / n;
  }

 private:
  double model_ = 0, build_ = 0, solve_ = 0, integration_ = 0, recording_ = 0, rhs_ = 0;
  double median_ = 0, maximum_ = 0;
  long ticks_ = 0;
  long runs_ = 0;
};

/// One run of `scenario` per iteration (no files), then StudyCounters::report.
inline void run_study_benchmark(benchmark::State& state, const studies::Scenario& scenario) {
  StudyCounters counters;
  for (auto _ : state) {
    state.PauseTiming();
    studies::ScenarioRun study(scenario);
    state.ResumeTiming();
    const auto outcome = study.run({});
    benchmark::DoNotOptimize(outcome.ticks_done);
    state.PauseTiming();
    counters.add(study.simulation(), outcome.ticks_done);
    state.ResumeTiming();
  }
  counters.report(state, scenario.t_end());
}

}  // namespace odilab::bench
