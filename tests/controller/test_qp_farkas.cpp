// Farkas certificates of infeasible QPs: the multipliers are checked against the two conditions
// of Farkas' lemma computed here from the problem (stationarity and a positive gap), the rows
// they name against the conflict built into each problem, and their existence against the
// solver's own verdict (Status::Infeasible) on random problems.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "odilab/controller/qp/farkas.hpp"
#include "odilab/controller/qp/solver.hpp"

namespace odilab::controller::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Both conditions of Farkas' lemma, from the problem and the multipliers alone.
void expect_proves_infeasibility(const Problem& p, const FarkasCertificate& c) {
  ASSERT_EQ(c.y_eq.size(), p.num_equalities());
  ASSERT_EQ(c.z_lower.size(), p.num_rows());
  ASSERT_EQ(c.w_upper.size(), p.num_variables());
  for (const Eigen::VectorXd* v : {&c.z_lower, &c.z_upper, &c.w_lower, &c.w_upper}) {
    EXPECT_TRUE(v->size() == 0 || v->minCoeff() >= 0.0) << v->transpose();
  }
  Eigen::VectorXd combination = c.w_lower - c.w_upper;
  double gap = 0;
  if (p.num_equalities() > 0) {
    combination += p.A_eq.transpose() * c.y_eq;
    gap += p.b_eq.dot(c.y_eq);
  }
  if (p.num_rows() > 0) {
    combination += p.C.transpose() * (c.z_lower - c.z_upper);
  }
  for (int i = 0; i < p.num_rows(); ++i) {
    gap += (c.z_lower[i] > 0 ? p.l[i] * c.z_lower[i] : 0.0) -
           (c.z_upper[i] > 0 ? p.u[i] * c.z_upper[i] : 0.0);
  }
  for (int j = 0; j < p.num_variables(); ++j) {
    gap += (c.w_lower[j] > 0 ? p.lb[j] * c.w_lower[j] : 0.0) -
           (c.w_upper[j] > 0 ? p.ub[j] * c.w_upper[j] : 0.0);
  }
  // The combination vanishes (to the tolerance, relative to the multipliers) while the sides
  // combine to 1: 0 >= 1 for any x.
  EXPECT_LE(combination.lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_NEAR(combination.lpNorm<Eigen::Infinity>(), c.stationarity, 1e-12);
  EXPECT_NEAR(gap, 1.0, 1e-7);
}

Problem unit_problem(int n, int n_eq, int n_rows) {
  Problem p = Problem::zeros(n, n_eq, n_rows);
  p.H.setIdentity();
  return p;
}

TEST(FarkasCertificate, NamesTheRowsAndTheBoundThatConflictAndNotTheOthers) {
  // x0 >= 1, x0 + x1 <= 0, x1 >= 0 conflict; x2 <= 5 and x0 - x2 <= 10 do not.
  Problem p = unit_problem(3, 0, 4);
  p.C.row(0) << 1, 0, 0;
  p.l[0] = 1;
  p.C.row(1) << 1, 1, 0;
  p.u[1] = 0;
  p.C.row(2) << 0, 0, 1;
  p.u[2] = 5;
  p.C.row(3) << 1, 0, -1;
  p.u[3] = 10;
  p.lb[1] = 0;
  ASSERT_EQ(Solver().solve(p).status, Status::Infeasible);
  const auto c = farkas_certificate(p);
  ASSERT_TRUE(c.has_value());
  expect_proves_infeasibility(p, *c);
  EXPECT_TRUE(c->row_in_conflict(0));
  EXPECT_TRUE(c->row_in_conflict(1));
  EXPECT_FALSE(c->row_in_conflict(2));
  EXPECT_FALSE(c->row_in_conflict(3));
  EXPECT_TRUE(c->bound_in_conflict(1));
  EXPECT_FALSE(c->bound_in_conflict(0));
  EXPECT_FALSE(c->bound_in_conflict(2));
  // The three multipliers are equal (x0 >= 1, -(x0 + x1) >= 0, x1 >= 0 sum to 0 >= 1).
  EXPECT_NEAR(c->z_lower[0], c->z_upper[1], 1e-9);
  EXPECT_NEAR(c->z_lower[0], c->w_lower[1], 1e-9);
}

TEST(FarkasCertificate, BothSidesOfOneRowAndInconsistentEqualities) {
  Problem sides = unit_problem(2, 0, 2);
  sides.C.row(0) << 3, 4;  // 1 <= 3 x0 + 4 x1 <= 0
  sides.l[0] = 1;
  sides.u[0] = 0;
  sides.C.row(1) << 1, -1;
  sides.l[1] = -1;
  const auto c = farkas_certificate(sides);
  ASSERT_TRUE(c.has_value());
  expect_proves_infeasibility(sides, *c);
  EXPECT_GT(c->z_lower[0], 0);
  EXPECT_GT(c->z_upper[0], 0);
  EXPECT_FALSE(c->row_in_conflict(1));

  Problem eq = unit_problem(3, 3, 0);
  eq.A_eq << 1, 1, 0, 2, 2, 0, 0, 0, 1;  // x0 + x1 = 1 and 2 x0 + 2 x1 = 3; x2 = 7
  eq.b_eq << 1, 3, 7;
  const auto e = farkas_certificate(eq);
  ASSERT_TRUE(e.has_value());
  expect_proves_infeasibility(eq, *e);
  EXPECT_TRUE(e->equality_in_conflict(0));
  EXPECT_TRUE(e->equality_in_conflict(1));
  EXPECT_FALSE(e->equality_in_conflict(2));
}

TEST(FarkasCertificate, NoneForFeasibleConstraints) {
  Problem p = unit_problem(3, 1, 2);
  p.A_eq << 1, 1, 1;
  p.b_eq << 1;
  p.C << 1, 0, 0, 1, 1, 0;
  p.l << 0.2, -kInf;
  p.u << kInf, 0.5;  // x = (0.2, 0.2, 0.6) satisfies everything
  p.lb.setConstant(0.0);
  EXPECT_EQ(Solver().solve(p).status, Status::Optimal);
  EXPECT_FALSE(farkas_certificate(p).has_value());
  // A single point: feasible, though every side is active.
  p.l[1] = 0.4;
  p.u[1] = 0.4;
  p.lb[0] = 0.2;
  p.ub[0] = 0.2;
  EXPECT_EQ(Solver().solve(p).status, Status::Optimal);
  EXPECT_FALSE(farkas_certificate(p).has_value());
}

TEST(FarkasCertificate, ExistsExactlyWhenTheSolverFindsTheProblemInfeasible) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  int infeasible = 0;
  for (int trial = 0; trial < 200; ++trial) {
    SCOPED_TRACE(trial);
    const int n = 6;
    const int rows = 9;
    Problem p = unit_problem(n, 1, rows);
    Eigen::VectorXd x0(n);
    for (int j = 0; j < n; ++j) {
      x0[j] = normal(rng);
    }
    for (int i = 0; i < rows - 1; ++i) {
      for (int j = 0; j < n; ++j) {
        p.C(i, j) = normal(rng);
      }
      const double s = p.C.row(i).dot(x0);
      p.l[i] = i < 2 || uniform(rng) < 0.7 ? s - uniform(rng) : -kInf;
      p.u[i] = s + uniform(rng);
    }
    for (int j = 0; j < n; ++j) {
      p.A_eq(0, j) = normal(rng);
    }
    p.b_eq[0] = p.A_eq.row(0).dot(x0);
    // The last row: minus the sum of rows 0 and 1, with a lower side that contradicts their
    // lower sides in half of the trials ((C_0 + C_1) x <= l_0 + l_1 - 0.1), and that x0
    // satisfies in the others.
    p.C.row(rows - 1) = -(p.C.row(0) + p.C.row(1));
    const bool conflict = trial % 2 == 0;
    p.l[rows - 1] = conflict ? -(p.l[0] + p.l[1]) + 0.1 : p.C.row(rows - 1).dot(x0) - 0.5;
    const Status status = Solver().solve(p).status;
    const auto c = farkas_certificate(p);
    EXPECT_EQ(c.has_value(), status == Status::Infeasible) << to_string(status);
    EXPECT_EQ(c.has_value(), conflict);
    if (c) {
      ++infeasible;
      expect_proves_infeasibility(p, *c);
      EXPECT_TRUE(c->row_in_conflict(rows - 1));  // every conflict needs the contradicting row
    }
  }
  EXPECT_EQ(infeasible, 100);
}

}  // namespace
}  // namespace odilab::controller::qp
