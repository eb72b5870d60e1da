// Warm start from the previous active set and reuse of the factorisation of H.

#include <gtest/gtest.h>

#include <random>

#include "constructed_qp.hpp"
#include "odilab/controller/qp/solver.hpp"

namespace odilab::controller::qp {
namespace {

TEST(QpWarmStart, SameSolutionAsColdInFewerIterationsOnSlowlyChangingSequences) {
  long cold_iterations = 0;
  long warm_iterations = 0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    testing::ConstructionOptions o;
    o.n = 10 + static_cast<int>(seed % 4) * 20;
    o.n_eq = o.n / 8;
    o.n_rows = 2 * o.n;
    o.active_fraction = 0.6;
    Problem p = testing::construct_qp(o, seed).problem;
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal;
    Solver cold;
    Solver warm;
    for (int k = 0; k < 30; ++k) {
      testing::drift(p, rng, normal, 0.01, 0.005);
      const Result& rc = cold.solve(p);
      const Result& rw = warm.solve(p, warm.result().active);
      ASSERT_EQ(rc.status, Status::Optimal) << rc.message();
      ASSERT_EQ(rw.status, Status::Optimal) << rw.message();
      EXPECT_LE((rw.x - rc.x).lpNorm<Eigen::Infinity>(),
                1e-8 * std::max(1.0, rc.x.lpNorm<Eigen::Infinity>()))
          << "seed " << seed << " step " << k;
      EXPECT_NEAR(rw.objective, rc.objective, 1e-9 * std::max(1.0, std::abs(rc.objective)));
      EXPECT_LE(rw.kkt.max(), 1e-8);
      EXPECT_EQ(rw.factorization_reused, k > 0);
      cold_iterations += rc.iterations;
      warm_iterations += rw.iterations;
    }
  }
  EXPECT_LT(warm_iterations, cold_iterations / 3)
      << "warm " << warm_iterations << ", cold " << cold_iterations;
}

TEST(QpWarmStart, WrongOrStaleWarmStartsStillGiveTheSolution) {
  testing::ConstructionOptions o;
  o.n = 30;
  o.n_eq = 3;
  o.n_rows = 50;
  const testing::ConstructedQp c = testing::construct_qp(o, 7);
  ActiveSet all_upper;
  all_upper.rows.assign(o.n_rows, Side::Upper);
  all_upper.bounds.assign(o.n, Side::Lower);
  Solver solver;
  const Result& r = solver.solve(c.problem, all_upper);
  ASSERT_EQ(r.status, Status::Optimal) << r.message();
  EXPECT_LE((r.x - c.x).lpNorm<Eigen::Infinity>(), 1e-8 * std::max(1.0, c.x.norm()));
  ActiveSet wrong_size;
  wrong_size.rows.assign(3, Side::Lower);
  EXPECT_EQ(solver.solve(c.problem, wrong_size).status, Status::Optimal);
  EXPECT_LE((solver.result().x - c.x).lpNorm<Eigen::Infinity>(), 1e-8 * std::max(1.0, c.x.norm()));
}

TEST(QpWarmStart, FactorisationIsRecomputedWhenHChanges) {
  testing::ConstructionOptions o;
  o.n = 12;
  Problem p = testing::construct_qp(o, 3).problem;
  Solver solver;
  EXPECT_FALSE(solver.solve(p).factorization_reused);
  EXPECT_TRUE(solver.solve(p).factorization_reused);
  const Eigen::VectorXd x_before = solver.result().x;
  p.H *= 2.0;
  const Result& r = solver.solve(p);
  EXPECT_FALSE(r.factorization_reused);
  ASSERT_EQ(r.status, Status::Optimal);
  Solver fresh;
  EXPECT_LE((fresh.solve(p).x - r.x).norm(), 1e-12 * std::max(1.0, r.x.norm()));
  EXPECT_GT((r.x - x_before).norm(), 1e-6);
}

TEST(QpWarmStart, ActiveSetFactorisationIsKeptOnlyForUnchangedNormalsAndHessian) {
  testing::ConstructionOptions o;
  o.n = 25;
  o.n_eq = 3;
  o.n_rows = 40;
  o.active_fraction = 0.6;
  Problem p = testing::construct_qp(o, 11).problem;
  Solver solver;
  Solver fresh;
  const auto expect_cold_solution = [&](const Result& r) {
    ASSERT_EQ(r.status, Status::Optimal) << r.message();
    const Result& rc = fresh.solve(p);
    ASSERT_EQ(rc.status, Status::Optimal) << rc.message();
    EXPECT_LE((r.x - rc.x).lpNorm<Eigen::Infinity>(),
              1e-8 * std::max(1.0, rc.x.lpNorm<Eigen::Infinity>()));
  };
  EXPECT_FALSE(solver.solve(p).active_set_reused);
  p.g(0) += 0.01;
  p.l.array() -= 0.001;
  const Result& same_normals = solver.solve(p, solver.result().active);
  EXPECT_TRUE(same_normals.active_set_reused);
  expect_cold_solution(same_normals);
  p.C(1, 2) += 1e-3;
  const Result& changed_c = solver.solve(p, solver.result().active);
  EXPECT_FALSE(changed_c.active_set_reused);
  expect_cold_solution(changed_c);
  p.A_eq(0, 0) += 1e-3;
  const Result& changed_a = solver.solve(p, solver.result().active);
  EXPECT_FALSE(changed_a.active_set_reused);
  expect_cold_solution(changed_a);
  p.H *= 1.5;
  const Result& changed_h = solver.solve(p, solver.result().active);
  EXPECT_FALSE(changed_h.active_set_reused);
  expect_cold_solution(changed_h);
  ActiveSet other = solver.result().active;
  ASSERT_GT(other.size(), 0);
  other.rows.assign(o.n_rows, Side::Inactive);
  other.bounds.assign(o.n, Side::Inactive);
  const Result& other_start = solver.solve(p, other);
  EXPECT_FALSE(other_start.active_set_reused);
  expect_cold_solution(other_start);
  EXPECT_FALSE(solver.solve(p).active_set_reused);  // cold
}

TEST(QpWarmStart, KeptFactorisationStaysAccurateOverLongSequences) {
  testing::ConstructionOptions o;
  o.n = 40;
  o.n_eq = 8;
  o.n_rows = 60;
  o.active_fraction = 0.6;
  Problem p = testing::construct_qp(o, 21).problem;
  std::mt19937_64 rng(21);
  std::normal_distribution<double> normal;
  Solver warm;
  Solver cold;
  int reused = 0;
  for (int k = 0; k < 3000; ++k) {
    testing::drift(p, rng, normal, 0.01, 0.003);
    const Result& rw = warm.solve(p, warm.result().active);
    ASSERT_EQ(rw.status, Status::Optimal) << "step " << k << ": " << rw.message();
    EXPECT_LE(rw.kkt.max(), 1e-8);
    reused += rw.active_set_reused ? 1 : 0;
    if (k % 100 == 99) {
      const Result& rc = cold.solve(p);
      ASSERT_EQ(rc.status, Status::Optimal) << rc.message();
      EXPECT_LE((rw.x - rc.x).lpNorm<Eigen::Infinity>(),
                1e-8 * std::max(1.0, rc.x.lpNorm<Eigen::Infinity>()))
          << "step " << k;
    }
  }
  EXPECT_EQ(reused, 2999);
}

TEST(QpWarmStart, FailedCheckWithAKeptFactorisationIsRetriedAfresh) {
  testing::ConstructionOptions o;
  o.n = 15;
  const Problem p = testing::construct_qp(o, 4).problem;
  Solver solver;
  ASSERT_EQ(solver.solve(p).status, Status::Optimal);
  Settings impossible;
  impossible.kkt_tolerance = -1.0;  // every final check fails
  solver.set_settings(impossible);
  const Result& r = solver.solve(p, solver.result().active);
  EXPECT_EQ(r.status, Status::NumericalFailure);
  EXPECT_FALSE(r.active_set_reused);  // the retry entered the warm start afresh
}

}  // namespace
}  // namespace odilab::controller::qp
