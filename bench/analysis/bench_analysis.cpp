// Benchmarks of the analysis module: closed-form viability classification and nonlinear-gain
// trajectories (see docs/method.md for what they measure).

#include "odilab/analysis/adaptive_gains.hpp"
#include "odilab/analysis/saturated_ode.hpp"
#include "odilab/analysis/trajectory.hpp"

#include <benchmark/benchmark.h>

#include <cstddef>
#include <random>
#include <vector>

namespace {

using namespace odilab;

struct State {
  double h0;
  double hd0;
};

// A fixed set of random initial states (seeded), allocated before timing.
const std::vector<State>& states() {
  static const std::vector<State> s = [] {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> h(-0.02, 0.1);
    std::uniform_real_distribution<double> hd(-1.0, 1.0);
    std::vector<State> v(1 << 16);
    for (State& x : v) {
      x = {h(rng), hd(rng)};
    }
    return v;
  }();
  return s;
}

// Closed-form classification with gains fixed for the grid: the viable-map hot loop.
void BM_ClassifyFixedGains(benchmark::State& bench) {
  const analysis::ViabilityClassifier classify(analysis::gains_from_kp_xi(50.0, 1.2));
  const std::vector<State>& s = states();
  for (auto _ : bench) {
    std::size_t viable = 0;
    for (const State& x : s) {
      viable += classify(x.h0, x.hd0) ? 1u : 0u;
    }
    benchmark::DoNotOptimize(viable);
  }
  bench.SetItemsProcessed(bench.iterations() * static_cast<long>(s.size()));
}
BENCHMARK(BM_ClassifyFixedGains);

// The validating free function, gains given per call (one sqrt and the checks per point).
void BM_IsViableValidated(benchmark::State& bench) {
  const analysis::Gains gains = analysis::gains_from_kp_xi(50.0, 1.2);
  const std::vector<State>& s = states();
  for (auto _ : bench) {
    std::size_t viable = 0;
    for (const State& x : s) {
      viable += analysis::is_viable(gains, x.h0, x.hd0) ? 1u : 0u;
    }
    benchmark::DoNotOptimize(viable);
  }
  bench.SetItemsProcessed(bench.iterations() * static_cast<long>(s.size()));
}
BENCHMARK(BM_IsViableValidated);

// Nonlinear-gain trajectories to 3 s, rtol 1e-8, min h by event location: paper collision
// parameters (h_d = 0.04 m, xi = 1.2, phi_p = phi_v = 0.5 / h_d), gains adapted at
// (0.04 m, -0.2 m/s), initial states cycling through 256 perturbations.
void BM_NonlinearTrajectory(benchmark::State& bench, core::IntegratorMethod method) {
  const analysis::AdaptiveGains adapted = analysis::adaptive_gains(0.04, -0.2, 1.2);
  const analysis::NonlinearGains gains{adapted.gains, 12.5, 12.5, 0.04};
  core::IntegratorSettings settings;
  settings.method = method;
  settings.rtol = 1e-8;
  settings.atol = 1e-10;
  analysis::TrajectoryIntegrator integrator(gains, settings);
  const std::vector<State>& s = states();
  std::size_t i = 0;
  long rhs_evals = 0;
  long trajectories = 0;
  for (auto _ : bench) {
    const State& x = s[i++ % 256];
    const analysis::NumericalMinimum m = integrator.minimum(0.04, -0.2 + 0.2 * x.hd0, 3.0);
    benchmark::DoNotOptimize(m.value_m);
    rhs_evals += m.counters.rhs_evals;
    ++trajectories;
  }
  bench.SetItemsProcessed(trajectories);
  bench.counters["rhs_per_traj"] =
      benchmark::Counter(static_cast<double>(rhs_evals) / static_cast<double>(trajectories));
}
BENCHMARK_CAPTURE(BM_NonlinearTrajectory, cvode_adams, core::IntegratorMethod::CvodeAdams);
BENCHMARK_CAPTURE(BM_NonlinearTrajectory, cvode_bdf, core::IntegratorMethod::CvodeBdf);
BENCHMARK_CAPTURE(BM_NonlinearTrajectory, arkode_erk, core::IntegratorMethod::ArkodeErk);

}  // namespace
