#pragma once

/// @file
/// Scaled residuals of the KKT conditions of a qp::Problem at a candidate solution.

#include <Eigen/Core>

#include "odilab/controller/qp/problem.hpp"

namespace odilab::controller::qp {

struct Result;

/// Scaled KKT residuals; each is dimensionless and 0 at an exact solution.
///
/// With r = H x + g + A_eq' y + C' z + z_b and M = max(1, |z|, |z_b|, |y|) (infinity norms):
/// * stationarity = |r| / max(1, |Hx|, |g|, |A_eq'y|, |C'z|, |z_b|);
/// * primal = max over equality, row and bound sides of violation / max(1, |side|);
/// * dual_sign = max wrong-signed multiplier part / M (z > 0 at an active lower side, a
///   nonzero multiplier of an inactive side);
/// * complementarity = max |z_i| |C_i x - side_i| / (M max(1, |side_i|)), side_i the side
///   of the active set (the sign of z_i selects it when the active set names none).
struct KktResiduals {
  double stationarity = 0.0;
  double primal = 0.0;
  double dual_sign = 0.0;
  double complementarity = 0.0;

  /// The largest of the four.
  double max() const;
};

/// Size of the scratch vector of kkt_residuals: 2 n + n_eq + n_rows.
Eigen::Index kkt_work_size(const Problem& problem);

/// KKT residuals of `result` (x, y_eq, z_row, z_bound, active) for `problem`. `work`
/// (resized to kkt_work_size(problem); pass the same vector again) is scratch space so that
/// the call does not allocate.
KktResiduals kkt_residuals(const Problem& problem, const Result& result, Eigen::VectorXd& work);

/// Same, allocating its scratch space.
KktResiduals kkt_residuals(const Problem& problem, const Result& result);

}  // namespace odilab::controller::qp
