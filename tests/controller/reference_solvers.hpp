#pragma once

// Packaged optimisers (Debian 12) solving a qp::Problem, for cross-checks and benchmarks:
// Ipopt (interior point, bound relaxation off) and NLopt's SLSQP.

#include <Eigen/Core>

#include "odilab/controller/qp/problem.hpp"

namespace odilab::controller::qp::testing {

struct ReferenceResult {
  bool converged = false;
  Eigen::VectorXd x;       // (n)
  double objective = 0.0;  // 0.5 x'Hx + g'x
};

// Ipopt with tol = `tolerance`, exact constant Hessian and Jacobians, no output.
ReferenceResult solve_with_ipopt(const Problem& problem, double tolerance = 1e-10);

// NLopt LD_SLSQP from the projection of 0 onto the bounds.
ReferenceResult solve_with_slsqp(const Problem& problem, double tolerance = 1e-12);

}  // namespace odilab::controller::qp::testing
