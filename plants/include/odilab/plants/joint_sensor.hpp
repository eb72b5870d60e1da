#pragma once

/// @file
/// Joint encoders: one scalar Sensor (sensor.hpp) per joint, with the same parameters and
/// independent noise. Joint i's generator is seeded with seed_i, the i-th output (i = 0, 1, ...)
/// of the SplitMix64 sequence started at the common `seed`, so one seed fixes every joint's
/// noise and joints never share a stream. Per joint and per tick the model is the scalar one:
/// quantisation to `quantum_m` (read as rad for revolute joints), Gaussian noise, velocity by
/// finite difference at the control rate, the optional low-pass filter, and the delay.

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "odilab/plants/sensor.hpp"

namespace odilab::plants {

/// Seed of joint `joint` (>= 0) derived from the common seed (see the file comment).
std::uint64_t joint_seed(std::uint64_t seed, int joint);

/// What the controller receives at one tick: measured joint positions and rates.
struct JointMeasurement {
  Eigen::VectorXd q;  ///< measured positions [rad or m], one per joint
  Eigen::VectorXd v;  ///< estimated rates [rad/s or m/s], one per joint
};

/// Encoders of `joints` joints sharing one SensorParameters (its `seed` is the common seed).
/// Allocates at construction only: reset() and measure() do not allocate. Copyable.
class JointSensor {
 public:
  /// `joints` >= 1; throws core::InvalidInput naming "joints", or like require_valid().
  JointSensor(int joints, const SensorParameters& parameters);

  /// Restarts every joint's sensor at tick 0 (reseeds, forgets the history).
  void reset();
  /// The measurement delivered at the current tick from the true joint positions q and rates
  /// v (size joints() each; InvalidInput "q" or "v" otherwise); advances to the next tick. The
  /// returned reference stays valid until the next call.
  const JointMeasurement& measure(const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& v);

  /// Number of joints.
  int joints() const noexcept { return static_cast<int>(sensors_.size()); }
  /// The common parameters (joint i's sensor uses them with seed joint_seed(seed, i)).
  const SensorParameters& parameters() const noexcept { return parameters_; }

 private:
  SensorParameters parameters_;
  std::vector<Sensor> sensors_;
  JointMeasurement out_;
};

}  // namespace odilab::plants
