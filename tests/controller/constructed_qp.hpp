#pragma once

// QPs with a known solution: choose x*, the active sides and multipliers >= 0 (some zero,
// i.e. weakly active), then derive g and the sides so that (x*, multipliers) is a KKT point.

#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "odilab/controller/qp/problem.hpp"

namespace odilab::controller::qp::testing {

struct ConstructedQp {
  Problem problem;
  Eigen::VectorXd x;               // the solution (n)
  Eigen::VectorXd y_eq;            // its equality multipliers (n_eq)
  Eigen::VectorXd z_row;           // row multipliers (n_rows), sign convention of qp::Result
  Eigen::VectorXd z_bound;         // bound multipliers (n)
  bool unique_multipliers = true;  // false when duplicated rows make them non-unique
};

struct ConstructionOptions {
  int n = 10;
  int n_eq = 2;
  int n_rows = 10;
  double active_fraction = 0.5;  // of the room n - n_eq, shared by rows and bounds
  double weak_fraction = 0.2;    // active sides with multiplier exactly 0
  double condition = 1e3;        // condition number of H
  int duplicated_rows = 0;       // copies of active rows appended to C
};

// Deterministic in (options, seed).
ConstructedQp construct_qp(const ConstructionOptions& options, std::uint64_t seed);

/// One tick of a slowly changing sequence: g(i) += g_sigma N(0,1) for every variable, then each
/// row's two sides shifted together by side_sigma N(0,1) (draws from `normal` and `rng`, in that
/// order, so a caller's sequence is reproducible).
void drift(Problem& p, std::mt19937_64& rng, std::normal_distribution<double>& normal,
           double g_sigma, double side_sigma);

}  // namespace odilab::controller::qp::testing
