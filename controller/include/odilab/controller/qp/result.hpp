#pragma once

/// @file
/// The outcome of qp::Solver::solve(): status, primal and dual solution, active set.

#include <array>
#include <string_view>

#include <Eigen/Core>

#include "odilab/controller/qp/kkt.hpp"
#include "odilab/controller/qp/problem.hpp"

namespace odilab::controller::qp {

/// How a solve ended. Every expected outcome is a status, never an exception.
enum class Status {
  Optimal,           ///< x and the multipliers satisfy the KKT conditions to kkt_tolerance.
  Infeasible,        ///< The constraints have no common point (detected by the dual method).
  MaxIterations,     ///< Settings::max_iterations or max_proximal_iterations reached.
  NumericalFailure,  ///< Breakdown or KKT check failed; x must not be used.
  InvalidInput,      ///< Wrong dimensions or NaN in the problem; see Result::message().
};

/// The name of a status ("Optimal", "Infeasible", ...).
std::string_view to_string(Status status);

/// Solution of one QP. Multiplier signs follow the stationarity condition
///
///     H x + g + A_eq' y_eq + C' z_row + z_bound = 0,
///
/// so z_row(i) <= 0 when the lower side of row i is active, >= 0 when its upper side is
/// active, and 0 when it is inactive (likewise z_bound). x and the multipliers are
/// meaningful when status == Optimal; otherwise they hold the last iterate.
struct Result {
  Status status = Status::InvalidInput;
  Eigen::VectorXd x;            ///< Primal solution (n).
  Eigen::VectorXd y_eq;         ///< Equality multipliers (n_eq).
  Eigen::VectorXd z_row;        ///< Row multipliers (n_rows), sign gives the side.
  Eigen::VectorXd z_bound;      ///< Bound multipliers (n), sign gives the side.
  ActiveSet active;             ///< Active sides, weakly active ones (zero multiplier) included.
  double objective = 0.0;       ///< 0.5 x'Hx + g'x with the original H.
  int iterations = 0;           ///< Active-set changes after the (warm) start.
  int proximal_iterations = 0;  ///< Proximal-point iterations (0 when H is definite).
  double regularization = 0.0;  ///< rho added to the diagonal of H (0 when definite).
  bool factorization_reused = false;  ///< The Cholesky factor of the previous solve was kept.
  /// The factorisation of the active set was kept from the previous solve (same H, A_eq and
  /// C, warm start equal to the previous result's active set) instead of being entered
  /// afresh.
  bool active_set_reused = false;
  KktResiduals kkt;  ///< Scaled KKT residuals of (x, multipliers).

  /// Why the status is not Optimal (empty when it is), e.g. `C has 3 rows, expected 4`.
  std::string_view message() const { return std::string_view(message_.data()); }

  /// Sets the message (truncated to 255 characters); used by the solver.
  void set_message(std::string_view text);

 private:
  std::array<char, 256> message_{};
};

}  // namespace odilab::controller::qp
