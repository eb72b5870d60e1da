#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "odilab/core/error.hpp"
#include "odilab/plants/joint_sensor.hpp"
#include "odilab/plants/sensor.hpp"
#include "test_support.hpp"

namespace odilab::plants {
namespace {

using test::parameter_of;

// Step of the true rate at tick 1 (0 before) through the filter alone (no finite difference):
// the discrete filter's closed form is w_k = 1 - (1 - alpha)^k = 1 - exp(-2 pi fc k dt).
TEST(SensorLowPass, StepResponseMatchesTheClosedFormOfTheDiscreteFilter) {
  SensorParameters p;
  p.dt_s = 0.005;
  p.finite_difference = false;
  p.lowpass_cutoff_hz = 7.0;
  Sensor s(p);
  s.reset();
  EXPECT_EQ(s.measure(0.0, 0.0).xd_mps, 0.0);
  for (int k = 1; k <= 200; ++k) {
    const double expected = 1.0 - std::exp(-2.0 * std::numbers::pi * 7.0 * k * p.dt_s);
    EXPECT_NEAR(s.measure(0.0, 1.0).xd_mps, expected, 1e-14) << k;
  }
}

TEST(SensorLowPass, TimeConstantIsOneOverTwoPiFc) {
  // After one time constant tau = 1 / (2 pi fc) the step response reaches 1 - 1/e.
  SensorParameters p;
  p.dt_s = 0.001;
  p.finite_difference = false;
  p.lowpass_cutoff_hz = 1.0 / (2.0 * std::numbers::pi * 0.05);  // tau = 50 ms = 50 ticks
  Sensor s(p);
  s.reset();
  s.measure(0.0, 0.0);
  double w = 0.0;
  for (int k = 1; k <= 50; ++k) {
    w = s.measure(0.0, 2.0).xd_mps;
  }
  EXPECT_NEAR(w, 2.0 * (1.0 - std::exp(-1.0)), 1e-12);
}

TEST(SensorLowPass, FiltersTheFiniteDifferenceBeforeTheDelay) {
  // Position ramp x_k = 0.01 k (true rate 0.3 at tick 0): the finite difference is 2 m/s from
  // tick 1; filtered: w_k = 2 + (0.3 - 2) (1 - alpha)^k; delivered d = 2 ticks later.
  SensorParameters p;
  p.dt_s = 0.005;
  p.lowpass_cutoff_hz = 20.0;
  p.delay_ticks = 2;
  const double decay = std::exp(-2.0 * std::numbers::pi * 20.0 * 0.005);
  Sensor s(p);
  s.reset();
  for (int k = 0; k < 40; ++k) {
    const Measurement m = s.measure(0.01 * k, 0.3);
    const int j = std::max(0, k - 2);
    EXPECT_DOUBLE_EQ(m.x_m, 0.01 * j) << k;
    EXPECT_NEAR(m.xd_mps, 2.0 + (0.3 - 2.0) * std::pow(decay, j), 1e-12) << k;
  }
}

TEST(SensorLowPass, OffByDefaultAndResetForgetsTheFilterState) {
  SensorParameters p;
  EXPECT_EQ(p.lowpass_cutoff_hz, 0.0);
  p.finite_difference = false;
  Sensor s(p);
  s.reset();
  s.measure(0.0, 0.0);
  EXPECT_EQ(s.measure(0.0, 5.0).xd_mps, 5.0);

  p.lowpass_cutoff_hz = 3.0;
  Sensor f(p);
  f.reset();
  f.measure(0.0, 0.0);
  const double first = f.measure(0.0, 5.0).xd_mps;
  f.reset();
  EXPECT_EQ(f.measure(0.0, 0.0).xd_mps, 0.0);
  EXPECT_EQ(f.measure(0.0, 5.0).xd_mps, first);
}

TEST(SensorLowPass, RejectsABadCutoffNamingIt) {
  for (double bad :
       {-1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    SensorParameters p;
    p.lowpass_cutoff_hz = bad;
    try {
      Sensor s(p);
      ADD_FAILURE() << "no exception for " << bad;
    } catch (const core::InvalidInput& e) {
      EXPECT_EQ(e.parameter(), "lowpass");
    }
  }
}

SensorParameters noisy_parameters() {
  SensorParameters p;
  p.noise_sigma_m = 1e-3;
  p.quantum_m = 1e-5;
  p.lowpass_cutoff_hz = 30.0;
  p.delay_ticks = 1;
  p.seed = 2024;
  return p;
}

Eigen::VectorXd truth_q(int joints, int k) {
  Eigen::VectorXd q(joints);
  for (int i = 0; i < joints; ++i) {
    q(i) = 0.3 * std::sin(0.02 * k + i);
  }
  return q;
}

TEST(JointSensor, EachJointIsTheScalarSensorWithItsDerivedSeed) {
  const int n = 4;
  const SensorParameters p = noisy_parameters();
  JointSensor encoders(n, p);
  encoders.reset();
  std::vector<Sensor> scalar;
  for (int i = 0; i < n; ++i) {
    SensorParameters pi = p;
    pi.seed = joint_seed(p.seed, i);
    scalar.emplace_back(pi);
    scalar.back().reset();
  }
  const Eigen::VectorXd v = Eigen::VectorXd::Constant(n, 0.1);
  for (int k = 0; k < 100; ++k) {
    const Eigen::VectorXd q = truth_q(n, k);
    const JointMeasurement& m = encoders.measure(q, v);
    for (int i = 0; i < n; ++i) {
      const Measurement e = scalar[static_cast<std::size_t>(i)].measure(q(i), v(i));
      EXPECT_EQ(m.q(i), e.x_m);
      EXPECT_EQ(m.v(i), e.xd_mps);
    }
  }
}

TEST(JointSensor, SeedsAreDistinctAndDeterministic) {
  EXPECT_EQ(joint_seed(1, 0), joint_seed(1, 0));
  EXPECT_NE(joint_seed(1, 0), joint_seed(1, 1));
  EXPECT_NE(joint_seed(1, 0), joint_seed(2, 0));
  EXPECT_NE(joint_seed(1, 1), joint_seed(2, 0));  // not a shift of one stream
}

TEST(JointSensor, JointsGetIndependentNoiseAndTheSameSeedRepeats) {
  const int n = 3, ticks = 20000;
  SensorParameters p;
  p.noise_sigma_m = 1.0;
  p.seed = 5;
  JointSensor a(n, p), b(n, p);
  a.reset();
  b.reset();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd samples(n, ticks);
  for (int k = 0; k < ticks; ++k) {
    samples.col(k) = a.measure(zero, zero).q;
    EXPECT_EQ(b.measure(zero, zero).q, samples.col(k));
  }
  // Sample correlation of independent unit normals: standard error 1/sqrt(20000) = 0.007.
  const Eigen::MatrixXd c = samples * samples.transpose() / ticks;
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(c(i, i), 1.0, 0.05);
    for (int j = 0; j < i; ++j) {
      EXPECT_NEAR(c(i, j), 0.0, 0.035) << i << "," << j;
    }
  }
  a.reset();
  EXPECT_EQ(a.measure(zero, zero).q, samples.col(0));
}

TEST(JointSensor, RejectsBadSizesNamingThem) {
  EXPECT_EQ(parameter_of([] { JointSensor s(0, {}); }), "joints");
  SensorParameters bad;
  bad.lowpass_cutoff_hz = -2;
  EXPECT_EQ(parameter_of([&] { JointSensor s(2, bad); }), "lowpass");
  JointSensor s(2, {});
  s.reset();
  EXPECT_EQ(parameter_of([&] { s.measure(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(2)); }),
            "q");
  EXPECT_EQ(parameter_of([&] { s.measure(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(1)); }),
            "v");
}

}  // namespace
}  // namespace odilab::plants
