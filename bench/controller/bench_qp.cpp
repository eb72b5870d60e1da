// Dense QP solver on whole-body-control-like problems: cold, warm (previous tick's active
// set, same H and C, so the factorisations are kept) and warm with H changing every tick
// (refactorised, warm set entered afresh), against Ipopt and NLopt SLSQP on the same
// problems. Counters: median_us and p99_us per solve; the packaged optimisers also
// report ratio = their median / our warm median.

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "constructed_qp.hpp"
#include "odilab/controller/qp/solver.hpp"
#include "reference_solvers.hpp"

namespace qp = odilab::controller::qp;

namespace {

struct Config {
  int n;
  int n_eq;
  int n_rows;
  int n_active;
};

constexpr Config kConfigs[] = {
    {20, 6, 30, 10}, {40, 8, 60, 20}, {40, 10, 150, 30}, {80, 12, 150, 50}};
constexpr int kTicks = 200;

// A slowly changing sequence: g and the row sides drift a little each tick; with
// changing_hessian, H is rescaled slightly every tick too (so it is refactored).
std::vector<qp::Problem> make_sequence(const Config& c, bool changing_hessian) {
  qp::testing::ConstructionOptions o;
  o.n = c.n;
  o.n_eq = c.n_eq;
  o.n_rows = c.n_rows;
  o.active_fraction = static_cast<double>(c.n_active) / (c.n - c.n_eq);
  o.weak_fraction = 0.1;
  o.condition = 1e4;
  qp::Problem p = qp::testing::construct_qp(o, 42).problem;
  const Eigen::MatrixXd H0 = p.H;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  std::vector<qp::Problem> sequence;
  for (int k = 0; k < kTicks; ++k) {
    qp::testing::drift(p, rng, normal, 0.003, 0.001);
    if (changing_hessian) {
      p.H = (1.0 + 0.01 * std::sin(0.1 * k)) * H0;
    }
    sequence.push_back(p);
  }
  return sequence;
}

std::map<int, double>& warm_medians() {
  static std::map<int, double> medians;
  return medians;
}

double percentile(std::vector<double> samples, double q) {
  std::sort(samples.begin(), samples.end());
  const auto index = static_cast<std::size_t>(q * static_cast<double>(samples.size() - 1));
  return samples[index];
}

template <typename Solve>
std::vector<double> time_solves(benchmark::State& state, const std::vector<qp::Problem>& problems,
                                Solve&& solve) {
  std::vector<double> samples;
  for (auto _ : state) {
    for (const qp::Problem& p : problems) {
      const auto t0 = std::chrono::steady_clock::now();
      solve(p);
      const auto t1 = std::chrono::steady_clock::now();
      samples.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
  }
  state.counters["median_us"] = percentile(samples, 0.5);
  state.counters["p99_us"] = percentile(samples, 0.99);
  state.SetItemsProcessed(static_cast<std::int64_t>(samples.size()));
  return samples;
}

enum class Mode { Cold, Warm, WarmChangingH };

void BM_Qp(benchmark::State& state, int config, Mode mode, qp::Settings::Kernels kernels) {
  const Config& c = kConfigs[config];
  const auto problems = make_sequence(c, mode == Mode::WarmChangingH);
  qp::Settings settings;
  settings.kernels = kernels;
  qp::Solver solver(settings);
  solver.reserve(c.n, c.n_eq, c.n_rows);
  long failures = 0;
  long iterations = 0;
  const auto samples = time_solves(state, problems, [&](const qp::Problem& p) {
    const qp::Result& r =
        mode == Mode::Cold ? solver.solve(p) : solver.solve(p, solver.result().active);
    failures += r.status == qp::Status::Optimal ? 0 : 1;
    iterations += r.iterations;
  });
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["iterations"] =
      static_cast<double>(iterations) / static_cast<double>(samples.size());
  state.counters["active"] = solver.result().active.size();
  if (mode == Mode::Warm && kernels == qp::Settings::Kernels::Auto) {
    warm_medians()[config] = percentile(samples, 0.5);
  }
}

using Reference = qp::testing::ReferenceResult (*)(const qp::Problem&);

qp::testing::ReferenceResult ipopt(const qp::Problem& p) {
  return qp::testing::solve_with_ipopt(p, 1e-8);
}

qp::testing::ReferenceResult slsqp(const qp::Problem& p) {
  return qp::testing::solve_with_slsqp(p, 1e-10);
}

void BM_Reference(benchmark::State& state, int config, Reference reference) {
  const Config& c = kConfigs[config];
  auto problems = make_sequence(c, false);
  problems.resize(20);
  long failures = 0;
  const auto samples = time_solves(
      state, problems, [&](const qp::Problem& p) { failures += reference(p).converged ? 0 : 1; });
  state.counters["failures"] = static_cast<double>(failures);
  const auto warm = warm_medians().find(config);
  if (warm != warm_medians().end()) {
    state.counters["ratio"] = percentile(samples, 0.5) / warm->second;
  }
}

void register_all() {
  for (int i = 0; i < static_cast<int>(std::size(kConfigs)); ++i) {
    const Config& c = kConfigs[i];
    const std::string name =
        fmt::format("n{}_eq{}_rows{}_active{}", c.n, c.n_eq, c.n_rows, c.n_active);
    // The default kernels (AVX2 with FMA where the CPU has them), then the x86-64 baseline
    // kernels on the same problems (Settings::Kernels::Baseline).
    for (const auto& [suffix, kernels] :
         {std::pair{"", qp::Settings::Kernels::Auto},
          std::pair{"_baseline", qp::Settings::Kernels::Baseline}}) {
      for (const auto& [mode_name, mode] :
           {std::pair{"cold", Mode::Cold}, std::pair{"warm", Mode::Warm},
            std::pair{"warm_changing_H", Mode::WarmChangingH}}) {
        const std::string full = fmt::format("Qp/{}{}/{}", mode_name, suffix, name);
        benchmark::RegisterBenchmark(full.c_str(), BM_Qp, i, mode, kernels)
            ->Unit(benchmark::kMicrosecond);
      }
    }
    benchmark::RegisterBenchmark(("Ipopt/" + name).c_str(), BM_Reference, i, &ipopt)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
    benchmark::RegisterBenchmark(("Slsqp/" + name).c_str(), BM_Reference, i, &slsqp)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
  }
}

const bool registered = (register_all(), true);

}  // namespace
