#pragma once

/// @file
/// Which constraints of an infeasible qp::Problem conflict: a Farkas certificate, multipliers
/// that combine the constraints into the contradiction 0 >= 1.

#include <optional>

#include <Eigen/Core>

#include "odilab/controller/qp/problem.hpp"
#include "odilab/controller/qp/settings.hpp"

namespace odilab::controller::qp {

/// Multipliers of the equalities (y_eq, free) and of the lower and upper sides of the rows and
/// of the variable bounds (all >= 0, zero on a missing side). Farkas' lemma: if
///
///     A_eq' y_eq + C' (z_lower - z_upper) + (w_lower - w_upper) = 0          (stationarity)
///     b_eq' y_eq + l' z_lower - u' z_upper + lb' w_lower - ub' w_upper = 1     (gap > 0)
///
/// (missing sides left out), then every x with A_eq x = b_eq, l <= Cx <= u, lb <= x <= ub
/// would give 0 >= 1: the constraints have no common point, and those with a nonzero
/// multiplier are the ones that conflict.
struct FarkasCertificate {
  Eigen::VectorXd y_eq;              ///< n_eq
  Eigen::VectorXd z_lower, z_upper;  ///< n_rows each
  Eigen::VectorXd w_lower, w_upper;  ///< n each
  /// |A_eq' y_eq + C' (z_lower - z_upper) + w_lower - w_upper|_inf. The multipliers are found
  /// for the constraints scaled to unit normals (their entries then sum to about the number of
  /// constraints in conflict) and returned for the problem as given.
  double stationarity = 0;

  /// Row i takes part in the conflict (a multiplier of either side above `threshold` times
  /// the largest multiplier); likewise bound j and equality i.
  bool row_in_conflict(int i, double threshold = 1e-9) const;
  bool bound_in_conflict(int j, double threshold = 1e-9) const;
  bool equality_in_conflict(int i, double threshold = 1e-9) const;
  /// The largest |multiplier|.
  double largest() const;
};

/// The certificate of the smallest Euclidean norm (constraints scaled to unit normals) among
/// those of gap 1, found as the QP
///
///     minimise 0.5 |K w|^2  subject to  sides' w = 1,  w >= 0 (but the equalities' entries),
///
/// K the scaled normals of every finite side, solved by qp::Solver with `settings`; returned
/// when its stationarity |K w|_inf is at most `tolerance`, std::nullopt otherwise (the
/// constraints have a common point, or one too close to being infeasible to tell). The QP is
/// solved to the solver's KKT tolerance (1e-8) on its objective |K w|^2 / 2, so an infeasible
/// problem's |K w| comes out at 1e-14 to 2e-8; feasible ones of the tests leave it above 0.1.
/// Its cost: a dense QP with one variable per finite side (H of that size squared), solved only
/// when a QP has failed.
std::optional<FarkasCertificate> farkas_certificate(const Problem& problem, double tolerance = 1e-6,
                                                    const Settings& settings = {});

}  // namespace odilab::controller::qp
