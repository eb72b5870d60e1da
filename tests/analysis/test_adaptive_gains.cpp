// Eq. 27 and the rules for the cases the paper leaves open.

#include "odilab/analysis/adaptive_gains.hpp"
#include "odilab/analysis/saturated_ode.hpp"
#include "odilab/core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace odilab::analysis {
namespace {

AdaptiveGainsPolicy wide_policy() {
  return {1e-9, 1e9, false};
}

TEST(AdaptiveGains, HandComputedPaperCase) {
  // h0 = h_d = 0.04 m, hd0 = -0.2 m/s, xi = 1.2: hd0/h0 = -5 1/s,
  // Kv = 10 / (1 + sqrt(1 - 1/1.44)) = 6.4401005..., Kp = (Kv / 2.4)^2 = 7.2005025...
  const AdaptiveGains a = adaptive_gains(0.04, -0.2, 1.2);
  EXPECT_EQ(a.rule, AdaptiveGainsRule::Eq27);
  EXPECT_NEAR(a.gains.kv, 10.0 / (1.0 + std::sqrt(0.44 / 1.44)), 1e-13);
  EXPECT_NEAR(a.gains.kv, 6.4401005, 1e-6);
  EXPECT_NEAR(a.gains.kp, 7.2005025, 1e-6);
  EXPECT_TRUE(a.viable_at_activation);
}

TEST(AdaptiveGains, FastPoleThroughActivationStateAndTightTrajectory) {
  std::mt19937_64 rng(27);
  std::uniform_real_distribution<double> h_dist(1e-3, 0.2);
  std::uniform_real_distribution<double> hd_dist(-3.0, -1e-3);
  std::uniform_real_distribution<double> xi_dist(1.0, 5.0);
  for (int i = 0; i < 2000; ++i) {
    const double h0 = h_dist(rng);
    const double hd0 = hd_dist(rng);
    const double xi = i % 10 == 0 ? 1.0 : xi_dist(rng);
    const AdaptiveGains a = adaptive_gains(h0, hd0, xi, wide_policy());
    ASSERT_EQ(a.rule, AdaptiveGainsRule::Eq27);
    const double rate = hd0 / h0;
    EXPECT_NEAR(poles(a.gains).lambda_2.real(), rate, 1e-12 * std::abs(rate));
    EXPECT_NEAR(damping_ratio(a.gains), xi, 1e-12 * xi);
    const SaturatedOde ode(a.gains, h0, hd0);
    // The tight trajectory is the fast mode: the rounding of the gains (~1e-16) excites the slow
    // mode, whose share grows relative to the fast one, so compare relative to h0 as well.
    for (double t : {0.01, 0.1, 0.5, 1.0}) {
      const double tight = h0 * std::exp(rate * t);
      EXPECT_NEAR(ode.y(t), tight, 1e-9 * tight + 1e-13 * h0) << i << " t " << t;
    }
    const double one_time_constant = -1.0 / rate;
    EXPECT_NEAR(ode.y(one_time_constant) / (h0 * std::exp(-1.0)), 1.0, 1e-12) << i;
  }
}

TEST(AdaptiveGains, NotApproachingUsesKvMin) {
  const AdaptiveGainsPolicy policy{0.5, 100.0, false};
  for (double hd0 : {0.0, 0.3}) {
    const AdaptiveGains a = adaptive_gains(0.04, hd0, 1.5, policy);
    EXPECT_EQ(a.rule, AdaptiveGainsRule::NotApproaching);
    EXPECT_DOUBLE_EQ(a.gains.kv, 0.5);
    EXPECT_DOUBLE_EQ(a.gains.kp, (0.5 / 3.0) * (0.5 / 3.0));
    EXPECT_TRUE(a.viable_at_activation);
  }
  EXPECT_EQ(adaptive_gains(0.0, 0.0, 1.0, policy).rule, AdaptiveGainsRule::NotApproaching);
  EXPECT_TRUE(adaptive_gains(0.0, 0.0, 1.0, policy).viable_at_activation);
}

TEST(AdaptiveGains, SlowApproachRaisedToKvMinStaysViable) {
  const AdaptiveGainsPolicy policy{2.0, 100.0, false};
  const AdaptiveGains a = adaptive_gains(0.04, -0.001, 1.2, policy);  // eq. 27: Kv = 0.032
  EXPECT_EQ(a.rule, AdaptiveGainsRule::RaisedToKvMin);
  EXPECT_DOUBLE_EQ(a.gains.kv, 2.0);
  EXPECT_NEAR(damping_ratio(a.gains), 1.2, 1e-14);
  EXPECT_TRUE(a.viable_at_activation);
  EXPECT_GT(SaturatedOde(a.gains, 0.04, -0.001).minimum().value_m, -1e-300);
}

TEST(AdaptiveGains, GainsBlowingUpAsH0GoesToZeroAreClamped) {
  const AdaptiveGainsPolicy policy{0.01, 200.0, false};
  for (double h0 : {1e-4, 1e-12, 1e-320, 0.0}) {
    const AdaptiveGains a = adaptive_gains(h0, -0.5, 1.0, policy);
    EXPECT_EQ(a.rule, AdaptiveGainsRule::ClampedToKvMax) << h0;
    EXPECT_DOUBLE_EQ(a.gains.kv, 200.0);
    EXPECT_DOUBLE_EQ(a.gains.kp, 100.0 * 100.0);
    EXPECT_FALSE(a.viable_at_activation);  // the linear ODE cannot stop it in time
  }
}

TEST(AdaptiveGains, AlreadyViolatedUsesKvMax) {
  const AdaptiveGainsPolicy policy{0.01, 200.0, false};
  for (double hd0 : {-1.0, 0.0, 1.0}) {
    const AdaptiveGains a = adaptive_gains(-0.01, hd0, 2.0, policy);
    EXPECT_EQ(a.rule, AdaptiveGainsRule::AlreadyViolated);
    EXPECT_DOUBLE_EQ(a.gains.kv, 200.0);
    EXPECT_DOUBLE_EQ(a.gains.kp, 50.0 * 50.0);
    EXPECT_FALSE(a.viable_at_activation);
  }
}

TEST(AdaptiveGains, UnderdampedOnlyWhenAllowed) {
  try {
    (void)adaptive_gains(0.04, -0.2, 0.7);
    FAIL();
  } catch (const core::InvalidInput& e) {
    EXPECT_EQ(e.parameter(), "xi");
    EXPECT_EQ(std::string(e.what()),
              "invalid xi = 0.7: allowed xi >= 1 (critically damped or overdamped)");
  }
  const AdaptiveGains a = adaptive_gains(0.04, -0.2, 0.7, {1e-3, 1e3, true});
  EXPECT_EQ(a.rule, AdaptiveGainsRule::Eq27);
  EXPECT_NEAR(-a.gains.kv / 2.0, -5.0, 1e-13);  // real part of the poles matched
  EXPECT_NEAR(damping_ratio(a.gains), 0.7, 1e-14);
  EXPECT_FALSE(a.viable_at_activation);
  EXPECT_THROW((void)adaptive_gains(0.04, -0.2, 0.0, {1e-3, 1e3, true}), core::InvalidInput);
}

TEST(AdaptiveGains, InvalidPolicyAndStateNamed) {
  const auto parameter_of = [](auto call) {
    try {
      call();
    } catch (const core::InvalidInput& e) {
      return e.parameter();
    }
    return std::string("none");
  };
  EXPECT_EQ(parameter_of([] {
              (void)adaptive_gains(0.04, -0.2, 1.2, {0.0, 1.0, false});
            }),
            "kv_min");
  EXPECT_EQ(parameter_of([] {
              (void)adaptive_gains(0.04, -0.2, 1.2, {2.0, 1.0, false});
            }),
            "kv_max");
  EXPECT_EQ(parameter_of([] { (void)adaptive_gains(std::nan(""), -0.2, 1.2); }), "h0");
  EXPECT_EQ(parameter_of([] { (void)adaptive_gains(0.04, INFINITY, 1.2); }), "hd0");
  EXPECT_EQ(parameter_of([] { (void)adaptive_gains(0.04, -0.2, INFINITY); }), "xi");
}

}  // namespace
}  // namespace odilab::analysis
