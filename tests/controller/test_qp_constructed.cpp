// Thousands of seeded QPs with a constructed solution, n from 5 to 100.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>

#include "constructed_qp.hpp"
#include "odilab/controller/qp/solver.hpp"

namespace odilab::controller::qp {
namespace {

double relative_error(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() == 0) {
    return 0.0;
  }
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

testing::ConstructionOptions random_options(std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  testing::ConstructionOptions o;
  o.n = 5 + static_cast<int>(seed % 96);
  o.n_eq = seed % 4 == 0 ? 0 : static_cast<int>(uniform(rng) * o.n / 4);
  o.n_rows = static_cast<int>(uniform(rng) * 2 * o.n);
  o.active_fraction = uniform(rng);
  o.weak_fraction = seed % 3 == 0 ? 0.0 : 0.3 * uniform(rng);
  o.condition = std::pow(10.0, 1.0 + 5.0 * uniform(rng));
  return o;
}

struct Counts {
  int solved = 0;
  int total = 0;
};

void check_constructed(const testing::ConstructedQp& c, Solver& solver, std::uint64_t seed,
                       Counts& counts) {
  const Result& r = solver.solve(c.problem);
  ++counts.total;
  ASSERT_EQ(r.status, Status::Optimal) << "seed " << seed << ": " << r.message();
  EXPECT_LE(r.kkt.max(), 1e-8) << "seed " << seed;
  EXPECT_LE(relative_error(r.x, c.x), 1e-6) << "seed " << seed;
  if (c.unique_multipliers) {
    EXPECT_LE(relative_error(r.y_eq, c.y_eq), 1e-6) << "seed " << seed;
    EXPECT_LE(relative_error(r.z_row, c.z_row), 1e-6) << "seed " << seed;
    EXPECT_LE(relative_error(r.z_bound, c.z_bound), 1e-6) << "seed " << seed;
  }
  const double objective = 0.5 * c.x.dot(c.problem.H * c.x) + c.problem.g.dot(c.x);
  EXPECT_NEAR(r.objective, objective, 1e-8 * std::max(1.0, std::abs(objective))) << "seed " << seed;
  ++counts.solved;
}

TEST(QpConstructed, ThreeThousandSeededProblems) {
  Solver solver;
  Counts counts;
  for (std::uint64_t seed = 0; seed < 3000; ++seed) {
    check_constructed(testing::construct_qp(random_options(seed), seed), solver, seed, counts);
    if (::testing::Test::HasFatalFailure()) {
      return;
    }
  }
  EXPECT_EQ(counts.solved, 3000);
}

// The x86-64 baseline kernels solve the same problems as the default (AVX2 where the CPU
// has it) to the same truth; the two differ only by rounding.
TEST(QpConstructed, BaselineKernelsAgreeWithTheDefaultOnes) {
  Settings baseline_settings;
  baseline_settings.kernels = Settings::Kernels::Baseline;
  Solver baseline(baseline_settings);
  Solver automatic;
  Counts counts;
  for (std::uint64_t seed = 0; seed < 1000; ++seed) {
    const testing::ConstructedQp c = testing::construct_qp(random_options(seed), seed);
    check_constructed(c, baseline, seed, counts);
    if (::testing::Test::HasFatalFailure()) {
      return;
    }
    const Result& r = automatic.solve(c.problem);
    ASSERT_EQ(r.status, Status::Optimal) << "seed " << seed;
    EXPECT_LE(relative_error(r.x, baseline.result().x), 1e-8) << "seed " << seed;
  }
  EXPECT_EQ(counts.solved, 1000);
}

TEST(QpConstructed, DuplicatedActiveRowsAreDegenerateButSolved) {
  Solver solver;
  Counts counts;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    testing::ConstructionOptions o = random_options(seed + 100000);
    o.duplicated_rows = 1 + static_cast<int>(seed % 5);
    o.active_fraction = std::max(0.3, o.active_fraction);
    check_constructed(testing::construct_qp(o, seed), solver, seed, counts);
    if (::testing::Test::HasFatalFailure()) {
      return;
    }
  }
  EXPECT_EQ(counts.solved, 300);
}

TEST(QpConstructed, FullyActiveVertexAndOnlyWeaklyActiveSides) {
  Solver solver;
  Counts counts;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    testing::ConstructionOptions o = random_options(seed + 200000);
    o.active_fraction = 1.0;                      // as many active sides as free directions
    o.weak_fraction = seed % 2 == 0 ? 1.0 : 0.5;  // all (or half) with zero multiplier
    check_constructed(testing::construct_qp(o, seed), solver, seed, counts);
    if (::testing::Test::HasFatalFailure()) {
      return;
    }
  }
  EXPECT_EQ(counts.solved, 200);
}

}  // namespace
}  // namespace odilab::controller::qp
