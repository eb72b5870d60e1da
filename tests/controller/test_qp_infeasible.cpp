// Infeasible, degenerate and invalid problems: the right status, no NaN, no exception.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "odilab/controller/qp/solver.hpp"

namespace odilab::controller::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Problem identity_problem(int n, int n_eq, int n_rows) {
  Problem p = Problem::zeros(n, n_eq, n_rows);
  p.H.setIdentity();
  p.g.setLinSpaced(n, -1.0, 1.0);
  return p;
}

void expect_status(const Problem& p, Status expected) {
  Solver solver;
  const Result& r = solver.solve(p);
  EXPECT_EQ(r.status, expected) << r.message();
  EXPECT_FALSE(r.message().empty());
  EXPECT_TRUE(r.x.allFinite());
  EXPECT_TRUE(r.z_row.allFinite() && r.z_bound.allFinite() && r.y_eq.allFinite());
}

TEST(QpInfeasible, ContradictoryBounds) {
  Problem p = identity_problem(3, 0, 0);
  p.lb(1) = 2.0;
  p.ub(1) = 1.0;
  expect_status(p, Status::Infeasible);
}

TEST(QpInfeasible, ContradictoryRowSides) {
  Problem p = identity_problem(3, 0, 1);
  p.C.row(0) << 1, 2, 3;
  p.l(0) = 1.0;
  p.u(0) = 0.0;
  expect_status(p, Status::Infeasible);
}

TEST(QpInfeasible, RowAtMostMinusOneAndAtLeastOne) {
  Problem p = identity_problem(4, 0, 2);
  p.C.row(0) << 1, -1, 2, 0.5;
  p.C.row(1) = p.C.row(0);
  p.u(0) = -1.0;
  p.l(1) = 1.0;
  expect_status(p, Status::Infeasible);
}

TEST(QpInfeasible, RowsContradictingBounds) {
  Problem p = identity_problem(3, 0, 1);
  p.C.row(0) << 1, 1, 1;
  p.l(0) = 4.0;
  p.ub.setConstant(1.0);
  expect_status(p, Status::Infeasible);
}

TEST(QpInfeasible, InconsistentEqualities) {
  Problem p = identity_problem(4, 3, 0);
  p.A_eq.row(0) << 1, 2, 0, 0;
  p.A_eq.row(1) << 0, 1, 1, 0;
  p.A_eq.row(2) = p.A_eq.row(0) + p.A_eq.row(1);
  p.b_eq << 1, 2, 4;
  expect_status(p, Status::Infeasible);
}

TEST(QpInfeasible, ZeroRowWithInfeasibleSides) {
  Problem p = identity_problem(3, 0, 1);
  p.l(0) = 1.0;
  expect_status(p, Status::Infeasible);
}

TEST(QpDegenerate, ConsistentDependentEqualitiesAndZeroRows) {
  Problem p = identity_problem(4, 3, 2);
  p.A_eq.row(0) << 1, 2, 0, 0;
  p.A_eq.row(1) << 0, 1, 1, 0;
  p.A_eq.row(2) = 2.0 * p.A_eq.row(0) - p.A_eq.row(1);
  p.b_eq << 1, 2, 0;
  p.l(0) = -1.0;  // zero row, 0 in [-1, 1]
  p.u(0) = 1.0;
  p.C.row(1) << 0, 0, 0, 1;
  p.l(1) = 0.5;
  Solver solver;
  const Result& r = solver.solve(p);
  ASSERT_EQ(r.status, Status::Optimal) << r.message();
  EXPECT_LE(r.kkt.max(), 1e-10);
  EXPECT_NEAR((p.A_eq * r.x - p.b_eq).norm(), 0.0, 1e-12);
  EXPECT_NEAR(r.x(3), 0.5, 1e-12);
  EXPECT_EQ(r.active.rows[0], Side::Inactive);
}

TEST(QpDegenerate, MoreActiveConstraintsThanVariables) {
  // x in R^2 pushed to (1, 1) where five rows all hold with equality.
  Problem p = identity_problem(2, 0, 5);
  p.g << -5, -5;
  p.C << 1, 0, 0, 1, 1, 1, 2, 1, 1, 2;
  p.u << 1, 1, 2, 3, 3;
  Solver solver;
  const Result& r = solver.solve(p);
  ASSERT_EQ(r.status, Status::Optimal) << r.message();
  EXPECT_NEAR(r.x(0), 1.0, 1e-12);
  EXPECT_NEAR(r.x(1), 1.0, 1e-12);
  EXPECT_LE(r.kkt.max(), 1e-10);
  EXPECT_LE(r.active.size(), 2);
}

TEST(QpDegenerate, TwoSidedRowWithEqualSidesUsesOneSide) {
  Problem p = identity_problem(3, 0, 1);
  p.C.row(0) << 1, 1, 1;
  p.l(0) = 2.0;
  p.u(0) = 2.0;
  Solver solver;
  const Result& r = solver.solve(p);
  ASSERT_EQ(r.status, Status::Optimal) << r.message();
  EXPECT_NEAR(r.x.sum(), 2.0, 1e-12);
  EXPECT_NE(r.active.rows[0], Side::Inactive);
  EXPECT_LE(r.kkt.max(), 1e-10);
}

TEST(QpInvalidInput, DimensionMismatchesAndNaN) {
  Solver solver;
  Problem p = identity_problem(3, 1, 2);
  p.C.resize(2, 4);
  EXPECT_EQ(solver.solve(p).status, Status::InvalidInput);
  EXPECT_EQ(solver.result().message(), "C has 4 columns, expected 3");

  p = identity_problem(3, 1, 2);
  p.u.resize(1);
  EXPECT_EQ(solver.solve(p).status, Status::InvalidInput);
  EXPECT_EQ(solver.result().message(), "u has 1 entries, expected 2");

  p = identity_problem(3, 1, 2);
  p.g(2) = std::nan("");
  EXPECT_EQ(solver.solve(p).status, Status::InvalidInput);
  EXPECT_EQ(solver.result().message(), "g(2) = nan is not finite");

  p = identity_problem(3, 1, 2);
  p.lb(0) = std::nan("");
  EXPECT_EQ(solver.solve(p).status, Status::InvalidInput);
  EXPECT_EQ(validate(p), "lb(0) = nan is not a number");

  p = identity_problem(3, 0, 0);
  p.H(0, 1) = 1.0;
  EXPECT_EQ(solver.solve(p).status, Status::InvalidInput);

  p = identity_problem(3, 0, 0);
  p.H(2, 2) = -1.0;
  EXPECT_EQ(solver.solve(p).status, Status::InvalidInput);
  EXPECT_EQ(solver.result().message().substr(0, 31), "H is not positive semidefinite:");

  p = identity_problem(3, 0, 0);
  EXPECT_EQ(validate(p), "");
  EXPECT_EQ(solver.solve(p).status, Status::Optimal);
}

TEST(QpLimits, IterationLimitIsAStatus) {
  Problem p = identity_problem(10, 0, 10);
  p.C.setIdentity();
  p.g.setConstant(-10.0);
  p.u.setConstant(1.0);
  Settings settings;
  settings.max_iterations = 3;
  Solver solver(settings);
  EXPECT_EQ(solver.solve(p).status, Status::MaxIterations);
  settings.max_iterations = 100;
  solver.set_settings(settings);
  EXPECT_EQ(solver.solve(p).status, Status::Optimal);
  EXPECT_EQ(solver.result().iterations, 10);
}

TEST(QpSemidefinite, RegularisedAndProximalIterationsReachTheLpOptimum) {
  // min -x0 - x1 s.t. x0 + 2 x1 <= 4, 3 x0 + x1 <= 6, x >= 0: optimum (1.6, 1.2), -2.8.
  Problem p = Problem::zeros(2, 0, 2);
  p.g << -1, -1;
  p.C << 1, 2, 3, 1;
  p.u << 4, 6;
  p.lb.setZero();
  Solver solver;
  const Result& r = solver.solve(p);
  ASSERT_EQ(r.status, Status::Optimal) << r.message();
  EXPECT_GT(r.regularization, 0.0);
  EXPECT_NEAR(r.x(0), 1.6, 1e-8);
  EXPECT_NEAR(r.x(1), 1.2, 1e-8);
  EXPECT_NEAR(r.objective, -2.8, 1e-8);
}

TEST(QpSemidefinite, UnboundedLpIsNotOptimal) {
  Problem p = Problem::zeros(2, 0, 0);
  p.g << -1, 0;
  p.lb.setZero();
  Solver solver;
  EXPECT_NE(solver.solve(p).status, Status::Optimal);
}

}  // namespace
}  // namespace odilab::controller::qp
