// Closed-loop cases per second on one core: one case is a 5 s run of the single-constraint
// loop at 200 Hz (1000 ticks: sense, the formulation's row, the scalar QP, the plant step),
// with exact zero-order-hold stepping (target: >= 20,000 cases/s) and with each SUNDIALS
// method (a restart per tick). The loop is built once and run repeatedly, as a sweep worker
// does; the reported rate is `cases_per_second`, with the cost of one tick in `time_per_tick`
// (seconds, SI prefix).

#include <benchmark/benchmark.h>

#include "odilab/studies/closed_loop.hpp"

namespace {

using odilab::studies::ClosedLoop;
using odilab::studies::ClosedLoopConfig;

void closed_loop_cases(benchmark::State& state, const char* formulation, const char* stepping,
                       double noise_sigma) {
  ClosedLoopConfig c;
  c.set("formulation", formulation);
  c.set("stepping", stepping);
  c.hd0 = -0.2;
  c.noise_sigma = noise_sigma;
  c.t_end = 5.0;
  c.dt = 0.005;
  ClosedLoop loop(c);
  double sink = 0.0;
  for (auto _ : state) {
    const auto m = loop.run();
    sink += m.min_h_m;
    benchmark::DoNotOptimize(sink);
  }
  const double cases = static_cast<double>(state.iterations());
  state.counters["cases_per_second"] = benchmark::Counter(cases, benchmark::Counter::kIsRate);
  state.counters["time_per_tick"] =
      benchmark::Counter(cases * static_cast<double>(c.ticks()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK_CAPTURE(closed_loop_cases, adaptive_exact, "adaptive", "exact", 0.0)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(closed_loop_cases, adaptive_exact_noise, "adaptive", "exact", 1e-4)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(closed_loop_cases, damper_exact, "damper", "exact", 0.0)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(closed_loop_cases, viability_exact, "viability", "exact", 0.0)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(closed_loop_cases, cbf_exact, "cbf", "exact", 0.0)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(closed_loop_cases, adaptive_cvode_adams, "adaptive", "cvode-adams", 0.0)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(closed_loop_cases, adaptive_cvode_bdf, "adaptive", "cvode-bdf", 0.0)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(closed_loop_cases, adaptive_arkode_erk, "adaptive", "arkode-erk", 0.0)
    ->Unit(benchmark::kMillisecond);
