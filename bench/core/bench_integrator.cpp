// Cost of one zero-order-hold tick of odilab::core::Integrator: reset() with the state reached
// and a new held input, then advance_to(t + 5 ms), as the 200 Hz simulation loop does.
//
// Plants: the double integrator h'' = u (2 states) and a chain of 7 masses joined by springs
// and dampers, driven at the first mass (14 states). A PD law computed from the state every
// tick keeps the motion bounded however many ticks the benchmark runs; the reference input
// changes every tick so that the right-hand side is discontinuous at each tick.

#include "odilab/core/integrator.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace {

using odilab::core::AdvanceStatus;
using odilab::core::Integrator;
using odilab::core::IntegratorMethod;
using odilab::core::IntegratorSettings;
using ConstRef = const Eigen::Ref<const Eigen::VectorXd>&;
using Ref = Eigen::Ref<Eigen::VectorXd>;

constexpr double kTick = 0.005;  // [s], 200 Hz
constexpr Eigen::Index kMasses = 7;

/// Ticks `integrator` (whose rhs reads `u`) with a PD law on state[0], state[velocity].
void run_ticks(benchmark::State& state, Integrator& integrator, double& u,
               Eigen::Index velocity_index) {
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(integrator.dim());
  x0[0] = 0.1;
  integrator.reset(0.0, x0);
  long k = 0;
  const long rhs_before = integrator.counters().rhs_evals;
  const long steps_before = integrator.counters().steps;
  for (auto _ : state) {
    const double reference = 0.05 * std::sin(0.01 * static_cast<double>(k));
    u = -400.0 * (integrator.state()[0] - reference) - 40.0 * integrator.state()[velocity_index];
    // t_k = k dt from the integer index, never accumulated.
    integrator.reset(static_cast<double>(k) * kTick, integrator.state());
    ++k;
    if (integrator.advance_to(static_cast<double>(k) * kTick) != AdvanceStatus::ReachedStopTime) {
      state.SkipWithError(integrator.message().c_str());
      break;
    }
  }
  state.counters["rhs_per_tick"] =
      benchmark::Counter(static_cast<double>(integrator.counters().rhs_evals - rhs_before),
                         benchmark::Counter::kAvgIterations);
  state.counters["steps_per_tick"] =
      benchmark::Counter(static_cast<double>(integrator.counters().steps - steps_before),
                         benchmark::Counter::kAvgIterations);
}

IntegratorSettings settings_for(const benchmark::State& state) {
  IntegratorSettings settings;  // default tolerances, as a study would use them
  settings.method = static_cast<IntegratorMethod>(state.range(0));
  return settings;
}

void BM_DoubleIntegratorTick(benchmark::State& state) {
  double u = 0.0;
  Integrator integrator(
      2,
      [&u](double, ConstRef x, Ref xdot) {
        xdot[0] = x[1];
        xdot[1] = u;
        return 0;
      },
      settings_for(state));
  state.SetLabel(std::string(odilab::core::to_string(integrator.settings().method)));
  run_ticks(state, integrator, u, 1);
}

/// x = [q; v], q'' = -K q - D q' + u e_1 with K, D tridiagonal (springs and dampers between
/// neighbouring unit masses, the first one tied to the ground).
void BM_SpringChainTick(benchmark::State& state) {
  const double k_spring = 100.0;
  const double d_damper = 2.0;
  double u = 0.0;
  Integrator integrator(
      2 * kMasses,
      [&u, k_spring, d_damper](double, ConstRef x, Ref xdot) {
        const auto q = x.head(kMasses);
        const auto v = x.tail(kMasses);
        xdot.head(kMasses) = v;
        for (Eigen::Index i = 0; i < kMasses; ++i) {
          const double q_left = i > 0 ? q[i - 1] : 0.0;
          const double v_left = i > 0 ? v[i - 1] : 0.0;
          double force = -k_spring * (q[i] - q_left) - d_damper * (v[i] - v_left);
          if (i + 1 < kMasses) {
            force += k_spring * (q[i + 1] - q[i]) + d_damper * (v[i + 1] - v[i]);
          }
          xdot[kMasses + i] = force;
        }
        xdot[kMasses] += u;
        return 0;
      },
      settings_for(state));
  state.SetLabel(std::string(odilab::core::to_string(integrator.settings().method)));
  run_ticks(state, integrator, u, kMasses);
}

void all_methods(benchmark::internal::Benchmark* benchmark) {
  benchmark->ArgName("method");
  for (const auto method :
       {IntegratorMethod::CvodeAdams, IntegratorMethod::CvodeBdf, IntegratorMethod::ArkodeErk}) {
    benchmark->Arg(static_cast<long>(method));
  }
  benchmark->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_DoubleIntegratorTick)->Apply(all_methods);
BENCHMARK(BM_SpringChainTick)->Apply(all_methods);

}  // namespace
