#pragma once

/// @file
/// The dense convex quadratic program solved by qp::Solver, and the active set that
/// describes which inequality sides hold with equality at a solution.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace odilab::controller::qp {

/// A dense convex QP with n variables, n_eq equalities and n_rows two-sided rows:
///
///     minimise    0.5 x' H x + g' x
///     subject to  A_eq x = b_eq,   l <= C x <= u,   lb <= x <= ub.
///
/// Infinite entries of l, u, lb, ub (+-infinity) mean a missing side. H must be symmetric
/// positive semidefinite; a semidefinite H is regularised (see Settings::regularization).
/// A problem with n_eq = 0 (or n_rows = 0) may give A_eq (or C) any number of columns.
struct Problem {
  Eigen::MatrixXd H;     ///< Hessian (n x n), symmetric positive semidefinite.
  Eigen::VectorXd g;     ///< Linear cost (n).
  Eigen::MatrixXd A_eq;  ///< Equality matrix (n_eq x n).
  Eigen::VectorXd b_eq;  ///< Equality right-hand side (n_eq), finite.
  Eigen::MatrixXd C;     ///< Two-sided row matrix (n_rows x n).
  Eigen::VectorXd l;     ///< Row lower sides (n_rows), -infinity for none.
  Eigen::VectorXd u;     ///< Row upper sides (n_rows), +infinity for none.
  Eigen::VectorXd lb;    ///< Variable lower bounds (n), -infinity for none.
  Eigen::VectorXd ub;    ///< Variable upper bounds (n), +infinity for none.

  /// A problem of the given dimensions with H, g, A_eq, b_eq, C zero, rows and bounds
  /// unbounded (l = lb = -infinity, u = ub = +infinity).
  static Problem zeros(int n, int n_eq, int n_rows);

  int num_variables() const { return static_cast<int>(g.size()); }
  int num_equalities() const { return static_cast<int>(b_eq.size()); }
  int num_rows() const { return static_cast<int>(l.size()); }
};

/// Which side of a row or a bound holds with equality.
enum class Side : std::int8_t {
  Inactive,  ///< Neither side is in the active set.
  Lower,     ///< l_i = C_i x (row) or lb_i = x_i (bound) is in the active set.
  Upper,     ///< C_i x = u_i (row) or x_i = ub_i (bound) is in the active set.
};

/// The active inequality sides of a solution; equalities are always active. Used as a
/// warm start for the next solve (for example the previous control tick's QP).
struct ActiveSet {
  std::vector<Side> rows;    ///< Side of each two-sided row (n_rows).
  std::vector<Side> bounds;  ///< Side of each variable bound (n).

  /// Number of active sides (rows plus bounds).
  int size() const;
};

/// Checks dimensions and finiteness of `problem`. Returns an empty string when valid,
/// otherwise a one-line message such as `C has 5 columns, expected n = 4` or
/// `g(2) is NaN`. Allocates the message; Solver::solve() uses an allocation-free check.
std::string validate(const Problem& problem);

}  // namespace odilab::controller::qp
