// Independent cross-check against Ipopt (interior point) and NLopt SLSQP (SQP) on small
// random QPs whose solution is not known in advance.

#include <gtest/gtest.h>

#include <random>

#include "odilab/controller/qp/solver.hpp"
#include "reference_solvers.hpp"

namespace odilab::controller::qp {
namespace {

// Random strictly convex QP, feasible at x = 0 (so never infeasible), n in 3..15.
Problem random_problem(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int n = 3 + static_cast<int>(seed % 13);
  const int n_eq = static_cast<int>(seed % 3);
  const int n_rows = static_cast<int>(uniform(rng) * 2 * n);
  Problem p = Problem::zeros(n, n_eq, n_rows);
  const auto random = [&](int rows, int cols) {
    Eigen::MatrixXd m(rows, cols);
    for (int j = 0; j < cols; ++j) {
      for (int i = 0; i < rows; ++i) {
        m(i, j) = normal(rng);
      }
    }
    return m;
  };
  const Eigen::MatrixXd M = random(n, n);
  p.H = M * M.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  p.g = 5.0 * random(n, 1);
  p.A_eq = random(n_eq, n);
  p.C = random(n_rows, n);
  for (int i = 0; i < n_rows; ++i) {
    p.l(i) = uniform(rng) < 0.3 ? -std::numeric_limits<double>::infinity() : -0.1 - uniform(rng);
    p.u(i) = 0.1 + uniform(rng);
  }
  for (int i = 0; i < n; ++i) {
    if (uniform(rng) < 0.5) {
      p.lb(i) = -0.5 - uniform(rng);
      p.ub(i) = 0.5 + uniform(rng);
    }
  }
  return p;
}

TEST(QpCrossCheck, AgreesWithIpoptAndSlsqp) {
  Solver solver;
  int ipopt_checked = 0;
  int slsqp_checked = 0;
  int slsqp_agreed = 0;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const Problem p = random_problem(seed);
    const Result& r = solver.solve(p);
    ASSERT_EQ(r.status, Status::Optimal) << "seed " << seed << ": " << r.message();
    EXPECT_LE(r.kkt.max(), 1e-8);
    const double scale = std::max(1.0, std::abs(r.objective));
    const testing::ReferenceResult ipopt = testing::solve_with_ipopt(p);
    if (ipopt.converged) {
      ++ipopt_checked;
      EXPECT_NEAR(r.objective, ipopt.objective, 1e-7 * scale) << "seed " << seed;
      EXPECT_LE((r.x - ipopt.x).lpNorm<Eigen::Infinity>(), 1e-5) << "seed " << seed;
    }
    const testing::ReferenceResult slsqp = testing::solve_with_slsqp(p);
    if (slsqp.converged) {
      ++slsqp_checked;
      // SLSQP sometimes stops early, above the optimum; it must never beat it.
      EXPECT_GE(slsqp.objective, r.objective - 1e-7 * scale) << "seed " << seed;
      slsqp_agreed += std::abs(slsqp.objective - r.objective) <= 1e-6 * scale ? 1 : 0;
    }
  }
  EXPECT_GE(ipopt_checked, 95);
  EXPECT_GE(slsqp_checked, 80);
  EXPECT_GE(slsqp_agreed, slsqp_checked * 3 / 4)
      << "SLSQP agreed on " << slsqp_agreed << " of " << slsqp_checked;
}

}  // namespace
}  // namespace odilab::controller::qp
