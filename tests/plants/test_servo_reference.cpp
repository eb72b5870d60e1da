#include <gtest/gtest.h>

#include <random>

#include "odilab/plants/servo_reference.hpp"

namespace odilab::plants {
namespace {

TEST(HermiteReference, JoinsTheTwoSetPointsWithTheirRates) {
  const double dt = 0.005;
  const ReferencePoint start = hermite_reference(0.3, -1.2, 0.31, 0.7, dt, 0.0);
  const ReferencePoint end = hermite_reference(0.3, -1.2, 0.31, 0.7, dt, dt);
  EXPECT_DOUBLE_EQ(start.q, 0.3);
  EXPECT_DOUBLE_EQ(start.v, -1.2);
  EXPECT_NEAR(end.q, 0.31, 1e-15);
  EXPECT_NEAR(end.v, 0.7, 1e-12);
  // Outside the tick the curve is clamped to its ends.
  EXPECT_EQ(hermite_reference(0.3, -1.2, 0.31, 0.7, dt, -1.0).q, start.q);
  EXPECT_EQ(hermite_reference(0.3, -1.2, 0.31, 0.7, dt, 2 * dt).v, end.v);
}

// A reference double-integrated from a held acceleration (what the studies send) is followed
// exactly: q0 + v0 tau + a tau^2 / 2, v0 + a tau.
TEST(HermiteReference, IsTheDoubleIntegralOfAHeldAcceleration) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int trial = 0; trial < 200; ++trial) {
    const double q0 = u(rng), v0 = u(rng), a = 10 * u(rng), dt = 0.001 + 0.01 * (u(rng) + 3);
    const double q1 = q0 + dt * v0 + 0.5 * dt * dt * a;
    const double v1 = v0 + dt * a;
    for (int i = 0; i <= 10; ++i) {
      const double tau = dt * i / 10.0;
      const ReferencePoint r = hermite_reference(q0, v0, q1, v1, dt, tau);
      // Rounding: (q0 - q1) / dt loses about eps |q| / dt in the rate.
      EXPECT_NEAR(r.q, q0 + v0 * tau + 0.5 * a * tau * tau, 1e-13);
      EXPECT_NEAR(r.v, v0 + a * tau, 1e-11);
    }
  }
}

// Any cubic through its end values and slopes is reproduced, and v is the rate of q (central
// differences).
TEST(HermiteReference, ReproducesCubicsAndItsRateIsTheDerivative) {
  const double c0 = 0.2, c1 = -0.4, c2 = 3.0, c3 = -50.0, dt = 0.02;
  const auto cubic = [&](double t) { return c0 + c1 * t + c2 * t * t + c3 * t * t * t; };
  const auto rate = [&](double t) { return c1 + 2 * c2 * t + 3 * c3 * t * t; };
  for (int i = 1; i < 20; ++i) {
    const double tau = dt * i / 20.0;
    const ReferencePoint r = hermite_reference(cubic(0), rate(0), cubic(dt), rate(dt), dt, tau);
    EXPECT_NEAR(r.q, cubic(tau), 1e-15);
    EXPECT_NEAR(r.v, rate(tau), 1e-13);
    const double h = 2e-7;  // truncation q''' h^2 / 6 ~ 4e-9 here, rounding ~ 1e-10
    const double fd = (hermite_reference(0.1, 2.0, -0.3, 1.0, dt, tau + h).q -
                       hermite_reference(0.1, 2.0, -0.3, 1.0, dt, tau - h).q) /
                      (2 * h);
    EXPECT_NEAR(hermite_reference(0.1, 2.0, -0.3, 1.0, dt, tau).v, fd, 1e-7);
  }
}

}  // namespace
}  // namespace odilab::plants
