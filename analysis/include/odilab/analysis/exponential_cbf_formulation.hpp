#pragma once

/// @file
/// Exponential control barrier function with fixed real poles, for comparison.

#include "odilab/analysis/constraint_row.hpp"

#include <limits>

namespace odilab::analysis {

/// Parameters of ExponentialCbfFormulation.
struct ExponentialCbfParameters {
  double p1 = 10.0;  ///< first pole magnitude [1/s], finite, > 0 (pole at -p1)
  double p2 = 10.0;  ///< second pole magnitude [1/s], finite, > 0 (pole at -p2)
  /// Activation margin [m], > 0: active when h <= h_d; +inf (default): always active.
  double h_d = std::numeric_limits<double>::infinity();
};

/// Exponential CBF: hdd >= -(p1 + p2) hd - p1 p2 h, i.e. fixed gains Kv = p1 + p2,
/// Kp = p1 p2 (xi >= 1 always); no memory besides the activation flag.
class ExponentialCbfFormulation {
 public:
  /// Throws core::InvalidInput naming "p1", "p2" or "h_d".
  explicit ExponentialCbfFormulation(const ExponentialCbfParameters& parameters);

  /// Row for this tick. Throws core::InvalidInput if a state field is not finite.
  RowBound update(const ConstraintState& state);
  void reset();

  bool active() const { return active_; }
  const ExponentialCbfParameters& parameters() const { return parameters_; }

 private:
  ExponentialCbfParameters parameters_;
  bool active_ = false;
};

}  // namespace odilab::analysis
