#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "odilab/core/error.hpp"
#include "odilab/plants/sensor.hpp"

namespace odilab::plants {
namespace {

double truth(long k) {
  return 0.1 * std::cos(0.01 * static_cast<double>(k));
}

TEST(Sensor, WithoutNoiseDeliversTheStateAndFiniteDifferences) {
  SensorParameters p;
  p.dt_s = 0.01;
  Sensor s(p);
  s.reset();
  const Measurement m0 = s.measure(truth(0), -0.25);
  EXPECT_EQ(m0.x_m, truth(0));
  EXPECT_EQ(m0.xd_mps, -0.25);  // tick 0: the true initial rate
  for (long k = 1; k < 50; ++k) {
    const Measurement m = s.measure(truth(k), 123.0);
    EXPECT_EQ(m.x_m, truth(k));
    EXPECT_DOUBLE_EQ(m.xd_mps, (truth(k) - truth(k - 1)) / 0.01);
  }
  p.finite_difference = false;
  Sensor exact(p);
  exact.reset();
  exact.measure(0.0, 0.0);
  EXPECT_EQ(exact.measure(1.0, 0.5).xd_mps, 0.5);
}

TEST(Sensor, QuantisesToTheNearestStep) {
  SensorParameters p;
  p.quantum_m = 1e-3;
  Sensor s(p);
  s.reset();
  EXPECT_DOUBLE_EQ(s.measure(0.0123, 0.0).x_m, 0.012);
  EXPECT_DOUBLE_EQ(s.measure(0.0127, 0.0).x_m, 0.013);
  EXPECT_DOUBLE_EQ(s.measure(-0.0127, 0.0).x_m, -0.013);
}

TEST(Sensor, DelaysByWholeTicks) {
  SensorParameters p;
  p.delay_ticks = 3;
  p.dt_s = 0.5;
  Sensor s(p);
  s.reset();
  std::vector<Measurement> out;
  for (long k = 0; k < 10; ++k) {
    out.push_back(s.measure(static_cast<double>(k), 7.0));
  }
  for (long k = 0; k < 10; ++k) {
    const double expected_x = static_cast<double>(std::max(0L, k - 3));
    EXPECT_EQ(out[static_cast<std::size_t>(k)].x_m, expected_x) << k;
    // The finite difference of the delayed samples: 1 / dt = 2 m/s, except tick 0's true rate.
    EXPECT_EQ(out[static_cast<std::size_t>(k)].xd_mps, k <= 3 ? 7.0 : 2.0) << k;
  }
}

std::vector<double> noisy_sequence(std::uint64_t seed, long n) {
  SensorParameters p;
  p.noise_sigma_m = 1e-3;
  p.seed = seed;
  Sensor s(p);
  s.reset();
  std::vector<double> v;
  for (long k = 0; k < n; ++k) {
    v.push_back(s.measure(0.0, 0.0).x_m);
  }
  return v;
}

TEST(Sensor, SameSeedSameNumbersAndResetRestarts) {
  const auto a = noisy_sequence(42, 1000);
  const auto b = noisy_sequence(42, 1000);
  const auto c = noisy_sequence(43, 1000);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);

  SensorParameters p;
  p.noise_sigma_m = 1e-3;
  p.seed = 42;
  Sensor s(p);
  s.reset();
  s.measure(0.0, 0.0);
  s.measure(0.0, 0.0);
  s.reset();
  EXPECT_EQ(s.measure(0.0, 0.0).x_m, a[0]);
}

TEST(Sensor, NoiseHasTheRequestedStatistics) {
  const auto v = noisy_sequence(7, 40000);
  double mean = 0.0;
  for (double x : v) {
    mean += x;
  }
  mean /= static_cast<double>(v.size());
  double var = 0.0;
  for (double x : v) {
    var += (x - mean) * (x - mean);
  }
  var /= static_cast<double>(v.size() - 1);
  // Standard error of the mean 1e-3/200 = 5e-6; of the standard deviation ~3.5e-6.
  EXPECT_NEAR(mean, 0.0, 3e-5);
  EXPECT_NEAR(std::sqrt(var), 1e-3, 3e-5);
}

TEST(Sensor, RejectsBadParametersNamingThem) {
  auto parameter_of = [](SensorParameters p) {
    try {
      Sensor s(p);
    } catch (const core::InvalidInput& e) {
      return e.parameter();
    }
    return std::string("none");
  };
  SensorParameters p;
  p.dt_s = 0;
  EXPECT_EQ(parameter_of(p), "dt");
  p = {};
  p.noise_sigma_m = -1;
  EXPECT_EQ(parameter_of(p), "noise_sigma");
  p = {};
  p.quantum_m = NAN;
  EXPECT_EQ(parameter_of(p), "quantum");
  p = {};
  p.delay_ticks = -1;
  EXPECT_EQ(parameter_of(p), "delay");
}

}  // namespace
}  // namespace odilab::plants
