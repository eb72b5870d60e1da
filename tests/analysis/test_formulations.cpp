// Each formulation's row on hand-computed cases, with activation memory and edge cases.

#include "../support/parameter_of.hpp"
#include "odilab/analysis/formulations.hpp"
#include "odilab/analysis/sampled_row.hpp"
#include "odilab/core/error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace odilab::analysis {
namespace {

using odilab::test::parameter_of;

TEST(AdaptiveOdiFormulation, ActivationFreezeAndReactivation) {
  // The paper's rule as written: re-activation recomputes eq. 27 from the raw state.
  AdaptiveOdiParameters immediate{1.2, 0.04, 0.0, 0.0, {}};
  immediate.reactivation = ReactivationRule::Immediate;
  AdaptiveOdiFormulation f(immediate);
  RowBound row = f.update({0.05, -0.2, 0.0, 0.0});
  EXPECT_FALSE(row.active);
  EXPECT_TRUE(std::isinf(row.hdd_min));
  EXPECT_EQ(row.kp, 0.0);

  row = f.update({0.04, -0.2, 0.005, 0.0});  // activation: Kv = 6.4401005, Kp = 7.2005025
  ASSERT_TRUE(row.active);
  EXPECT_TRUE(row.activated);
  EXPECT_NEAR(row.kv, 6.4401005, 1e-6);
  EXPECT_NEAR(row.kp, 7.2005025, 1e-6);
  EXPECT_NEAR(row.hdd_min, 6.4401005 * 0.2 - 7.2005025 * 0.04, 1e-6);
  ASSERT_TRUE(f.activation().has_value());
  EXPECT_EQ(f.activation()->gains.rule, AdaptiveGainsRule::Eq27);
  EXPECT_DOUBLE_EQ(f.activation()->t_s, 0.005);

  const double kv = row.kv;
  row = f.update({0.035, -0.1, 0.01, 0.0});  // frozen gains
  EXPECT_FALSE(row.activated);
  EXPECT_DOUBLE_EQ(row.kv, kv);
  EXPECT_DOUBLE_EQ(row.hdd_min, -row.kv * -0.1 - row.kp * 0.035);

  EXPECT_FALSE(f.update({0.041, 0.1, 0.015, 0.0}).active);  // leaves the margin
  row = f.update({0.039, -0.1, 0.02, 0.0});                 // re-activation: new gains
  EXPECT_TRUE(row.activated);
  EXPECT_NEAR(row.kv, eq27_kv(-0.1 / 0.039, 1.2), 1e-12);
  EXPECT_DOUBLE_EQ(f.activation()->h0_m, 0.039);

  f.reset();
  EXPECT_FALSE(f.active());
  EXPECT_FALSE(f.activation().has_value());
}

AdaptiveOdiParameters with_rule(ReactivationRule rule) {
  AdaptiveOdiParameters p{1.2, 0.04, 0.0, 0.0, {}};
  p.reactivation = rule;
  p.h_band = 0.01;
  p.filter_window = 4;
  return p;
}

TEST(AdaptiveOdiFormulation, HysteresisLeavesOnlyAboveTheBand) {
  AdaptiveOdiFormulation f(with_rule(ReactivationRule::Hysteresis));
  ASSERT_TRUE(f.update({0.04, -0.2, 0.0, 0.0}).activated);
  const double kv = f.activation()->gains.gains.kv;
  RowBound row = f.update({0.045, 0.3, 0.005, 0.0});  // above h_d, inside the band: still on
  EXPECT_TRUE(row.active);
  EXPECT_FALSE(row.activated);
  EXPECT_DOUBLE_EQ(row.kv, kv);
  EXPECT_FALSE(f.update({0.0501, 0.3, 0.01, 0.0}).active);   // above h_d + h_band: off
  EXPECT_FALSE(f.update({0.045, -0.3, 0.015, 0.0}).active);  // re-entry needs h <= h_d again
  row = f.update({0.039, -0.1, 0.02, 0.0});
  EXPECT_TRUE(row.activated);
  EXPECT_NEAR(row.kv, eq27_kv(-0.1 / 0.039, 1.2), 1e-12);
}

TEST(AdaptiveOdiFormulation, FrozenReusesTheFirstGains) {
  AdaptiveOdiFormulation f(with_rule(ReactivationRule::Frozen));
  (void)f.update({0.04, -0.2, 0.0, 0.0});
  const double kv = f.activation()->gains.gains.kv;
  EXPECT_FALSE(f.update({0.041, 0.1, 0.005, 0.0}).active);
  const RowBound row = f.update({0.039, 0.5, 0.01, 0.0});  // a noisy "moving away" state
  EXPECT_TRUE(row.activated);
  EXPECT_DOUBLE_EQ(row.kv, kv);  // not kv_min
  f.reset();
  (void)f.update({0.039, 0.5, 0.0, 0.0});
  EXPECT_EQ(f.activation()->gains.rule, AdaptiveGainsRule::NotApproaching);
}

TEST(AdaptiveOdiFormulation, FilteredFitsALineThroughTheLastSamples) {
  // h = 0.06 - 0.2 t sampled every 5 ms with a wrong rate passed in: the least-squares line
  // recovers h and its slope exactly (to rounding) at the activation tick.
  AdaptiveOdiFormulation f(with_rule(ReactivationRule::Filtered));
  const double dt = 0.005;
  RowBound row;
  int k = 0;
  for (; k < 40 && !row.active; ++k) {
    const double t = k * dt;
    row = f.update({0.06 - 0.2 * t, 1.0 /* noise */, t, 0.0});
  }
  ASSERT_TRUE(row.activated);
  const double t_a = (k - 1) * dt;
  EXPECT_NEAR(f.activation()->h0_m, 0.06 - 0.2 * t_a, 1e-15);
  EXPECT_NEAR(f.activation()->hd0_mps, -0.2, 1e-12);
  EXPECT_NEAR(f.activation()->gains.gains.kv, eq27_kv(-0.2 / (0.06 - 0.2 * t_a), 1.2), 1e-9);
  // With one sample the raw state is used.
  AdaptiveOdiFormulation g(with_rule(ReactivationRule::Filtered));
  (void)g.update({0.03, -0.3, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(g.activation()->hd0_mps, -0.3);
}

TEST(AdaptiveOdiFormulation, SampledRuleThroughThePeriod) {
  AdaptiveOdiParameters p{1.2, 0.04, 0.0, 0.0, {}};
  p.policy.dt = 0.02;
  AdaptiveOdiFormulation f(p);
  (void)f.update({0.001, -0.5, 0.0, 0.0});
  EXPECT_EQ(f.activation()->gains.rule, AdaptiveGainsRule::ClampedToSampledKvMax);
  EXPECT_NEAR(f.activation()->gains.gains.kv * 0.02, sampled_kv_dt_max(1.2), 1e-12);
}

TEST(AdaptiveOdiFormulation, NonlinearGainsAndBoundRate) {
  AdaptiveOdiFormulation f({1.2, 0.04, 12.5, 25.0, {}});
  // Robot quantity moving at +0.1 m/s, bound approaching at +0.3 m/s: margin rate -0.2 m/s.
  RowBound row = f.update({0.04, 0.1, 0.0, 0.3});
  EXPECT_NEAR(f.activation()->hd0_mps, -0.2, 1e-15);
  const Gains base = f.activation()->gains.gains;
  row = f.update({0.02, 0.1, 0.005, 0.3});
  EXPECT_DOUBLE_EQ(row.kp, base.kp * 1.25);  // eq. 28: 1 + 12.5 * 0.02
  EXPECT_DOUBLE_EQ(row.kv, base.kv * 1.5);   // eq. 29: 1 + 25 * 0.02
  EXPECT_NEAR(row.hdd_min, -row.kv * -0.2 - row.kp * 0.02, 1e-14);
}

TEST(AdaptiveOdiFormulation, EdgeCasesAtActivation) {
  AdaptiveOdiFormulation f({1.0, 0.04, 0.0, 0.0, {0.5, 100.0, false}});
  f.update({0.03, 0.2, 0.0, 0.0});  // moving away
  EXPECT_EQ(f.activation()->gains.rule, AdaptiveGainsRule::NotApproaching);
  f.reset();
  const RowBound row = f.update({-0.01, -0.1, 0.0, 0.0});  // bound jumped past the state
  EXPECT_EQ(f.activation()->gains.rule, AdaptiveGainsRule::AlreadyViolated);
  EXPECT_DOUBLE_EQ(row.kv, 100.0);
  EXPECT_DOUBLE_EQ(row.hdd_min, 100.0 * 0.1 + 2500.0 * 0.01);
}

TEST(AdaptiveOdiFormulation, ValidatesParametersAndState) {
  EXPECT_EQ(parameter_of([] { AdaptiveOdiFormulation({0.5, 0.04, 0, 0, {}}); }), "xi");
  EXPECT_EQ(parameter_of([] { AdaptiveOdiFormulation({1.2, -0.04, 0, 0, {}}); }), "h_d");
  EXPECT_EQ(parameter_of([] { AdaptiveOdiFormulation({1.2, 0.04, -1, 0, {}}); }), "phi_p");
  EXPECT_EQ(parameter_of([] {
              AdaptiveOdiFormulation({1.2, 0.04, 0, 0, {0, 1, false}});
            }),
            "kv_min");
  AdaptiveOdiFormulation f({1.2, 0.04, 0.0, 0.0, {}});
  EXPECT_EQ(parameter_of([&] { f.update({NAN, 0.0, 0.0, 0.0}); }), "h");
  EXPECT_EQ(parameter_of([&] { f.update({0.0, 0.0, 0.0, INFINITY}); }), "bound_rate");
}

TEST(VelocityOdiFormulation, Equation23) {
  VelocityOdiFormulation f(VelocityOdiParameters{5.0});
  RowBound row = f.update({123.0, -0.2, 0.0, 0.0});  // h unused
  EXPECT_TRUE(row.active);
  EXPECT_TRUE(row.activated);
  EXPECT_DOUBLE_EQ(row.hdd_min, 1.0);
  EXPECT_EQ(row.kp, 0.0);
  EXPECT_EQ(row.kv, 5.0);
  row = f.update({0.0, 0.1, 0.005, -0.1});  // velocity margin 0.2 m/s
  EXPECT_FALSE(row.activated);
  EXPECT_DOUBLE_EQ(row.hdd_min, -1.0);
  EXPECT_EQ(parameter_of([] { VelocityOdiFormulation(VelocityOdiParameters{0.0}); }), "gamma");
}

TEST(VelocityDamperFormulation, Equation19) {
  VelocityDamperFormulation f({0.005, 2.0, 0.2, false, 0.0});
  EXPECT_FALSE(f.update({0.25, -0.5, 0.0, 0.0}).active);  // beyond h_i
  const RowBound row = f.update({0.1, -0.5, 0.005, 0.0});
  ASSERT_TRUE(row.active);
  EXPECT_DOUBLE_EQ(row.hdd_min, 60.0);  // -(hd + alpha h) / dt = -(-0.5 + 0.2) / 0.005
  EXPECT_DOUBLE_EQ(row.kp, 400.0);      // alpha / dt
  EXPECT_DOUBLE_EQ(row.kv, 200.0);      // 1 / dt
  EXPECT_NEAR(-0.5 + 0.005 * row.hdd_min, -2.0 * 0.1, 1e-15);  // hd + dt hdd = -alpha h
  VelocityDamperFormulation always({0.005, 2.0});
  EXPECT_TRUE(always.update({1e6, 0.0, 0.0, 0.0}).active);
}

TEST(VelocityDamperFormulation, AutomaticDampingFrozenAtActivation) {
  VelocityDamperFormulation f({0.005, 1.0, 0.1, true, 0.01});
  EXPECT_FALSE(f.update({0.12, -0.4, 0.0, 0.0}).active);
  RowBound row = f.update({0.08, -0.4, 0.005, 0.0});
  EXPECT_TRUE(row.activated);
  // xi_d = 0.1 / 0.08 * 0.4 + 0.01 = 0.51; alpha = xi_d / h_i = 5.1
  EXPECT_NEAR(f.alpha(), 5.1, 1e-14);
  EXPECT_NEAR(row.hdd_min, -(-0.4 + 5.1 * 0.08) / 0.005, 1e-10);  // = -1.6
  EXPECT_NEAR(row.hdd_min, -1.6, 1e-10);
  EXPECT_LE(row.hdd_min, 0.0);  // the activation state already satisfies the damper
  row = f.update({0.07, -0.5, 0.01, 0.0});
  EXPECT_NEAR(f.alpha(), 5.1, 1e-14);  // frozen
  EXPECT_NEAR(row.kp, 5.1 / 0.005, 1e-9);
  f.update({0.11, 0.0, 0.015, 0.0});   // leaves
  f.update({-0.01, -0.2, 0.02, 0.0});  // re-activates with h0 <= 0: h0 floored at 1e-3 h_i
  EXPECT_NEAR(f.alpha(), (0.1 / 1e-4 * 0.2 + 0.01) / 0.1, 1e-9);
  EXPECT_EQ(parameter_of([] { VelocityDamperFormulation({0.005, 1, INFINITY, true, 0}); }), "h_i");
  EXPECT_EQ(parameter_of([] { VelocityDamperFormulation({0.005, 1, 0.1, true, -1}); }), "offset");
  EXPECT_EQ(parameter_of([] { VelocityDamperFormulation({0.0, 1, 0.1, false, 0}); }), "dt");
  EXPECT_EQ(parameter_of([] { VelocityDamperFormulation({0.005, 0, 0.1, false, 0}); }), "alpha");
}

TEST(ViabilityFormulation, NextStateOnTheViabilityBoundary) {
  ViabilityFormulation f({0.01, 2.0});
  const double h = 0.1;
  const double hd = -0.5;
  const RowBound row = f.update({h, hd, 0.0, 0.0});
  ASSERT_TRUE(row.active);
  EXPECT_FALSE(f.braking());
  // discriminant = 4e-4 + 1.6 - 0.04 = 1.5604: w_min = (0.02 - sqrt(1.5604)) / 2
  const double w_min = 0.5 * (0.02 - std::sqrt(1.5604));
  EXPECT_NEAR(row.hdd_min, (w_min - hd) / 0.01, 1e-12);
  // With hdd = hdd_min the next state satisfies w = -sqrt(2 a h+) exactly.
  const double w = hd + 0.01 * row.hdd_min;
  const double h_next = h + 0.01 * hd + 0.5 * 0.01 * 0.01 * row.hdd_min;
  EXPECT_NEAR(w, -std::sqrt(2.0 * 2.0 * h_next), 1e-12);
  EXPECT_NEAR(row.hdd_min, -row.kv * hd - row.kp * h, 1e-9);  // equivalent gains
}

TEST(ViabilityFormulation, ContinuousLimitAndBrakingSwitch) {
  ViabilityFormulation fine({1e-7, 2.0});
  const RowBound row = fine.update({0.1, -0.3, 0.0, 0.0});
  // w_min -> -sqrt(2 a h): hd + dt hdd = w_min
  EXPECT_NEAR(-0.3 + 1e-7 * row.hdd_min, -std::sqrt(0.4), 1e-6);

  ViabilityFormulation f({0.01, 2.0});
  // w0 = -(2 h / dt + hd) = 1.8 > 0: no braking rate is viable one tick ahead; the row is the
  // position bound h+ = h + dt hd + dt^2 hdd / 2 >= 0, hdd >= 380.
  const RowBound brake = f.update({0.001, -2.0, 0.0, 0.0});
  EXPECT_TRUE(f.braking());
  EXPECT_NEAR(brake.hdd_min, 380.0, 1e-9);
  EXPECT_NEAR(0.001 - 2.0 * 0.01 + 0.5 * 1e-4 * brake.hdd_min, 0.0, 1e-15);
}

// Independent truth: the smallest hdd on a fine scan such that the next state satisfies
// h+ >= 0 and hd+ >= -sqrt(2 a h+). The row must match it on both sides of the switch, and
// a worse state (closer, faster) must never demand less.
TEST(ViabilityFormulation, RowIsTheSmallestViableAccelerationByScan) {
  const double a = 2.0;
  const double dt = 0.01;
  ViabilityFormulation f({dt, a});
  auto viable_next = [&](double h, double hd, double hdd) {
    const double h_next = h + dt * hd + 0.5 * dt * dt * hdd;
    const double hd_next = hd + dt * hdd;
    return h_next >= 0.0 && hd_next >= -std::sqrt(2.0 * a * std::max(h_next, 0.0));
  };
  const double h = 0.001;
  double previous = -INFINITY;
  for (int k = 0; k <= 400; ++k) {
    const double hd = -0.01 * k;  // 0 .. -4 m/s, through the switch at hd = -0.2
    const RowBound row = f.update({h, hd, 0.0, 0.0});
    EXPECT_TRUE(viable_next(h, hd, row.hdd_min + 1e-9)) << hd;
    EXPECT_FALSE(viable_next(h, hd, row.hdd_min - 1e-3)) << hd;
    EXPECT_GE(row.hdd_min, previous - 1e-9) << hd;
    previous = row.hdd_min;
  }
  // Violated margin (e.g. after a bound jump): recovery to h+ >= 0 in one tick.
  const RowBound recover = f.update({-0.002, 0.0, 0.0, 0.0});
  EXPECT_TRUE(f.braking());
  EXPECT_NEAR(recover.hdd_min, 2.0 * 0.002 / (dt * dt), 1e-9);
}

TEST(ViabilityFormulation, EstimatedDecelerationAtActivation) {
  ViabilityFormulation f({0.005, 0.0, 0.05, 1e-3});
  EXPECT_FALSE(f.update({0.06, -0.3, 0.0, 0.0}).active);
  EXPECT_TRUE(f.update({0.05, -0.3, 0.005, 0.0}).activated);
  EXPECT_NEAR(f.deceleration(), 0.09 / 0.1, 1e-15);  // hd0^2 / (2 h_d)
  f.update({0.045, -0.9, 0.01, 0.0});
  EXPECT_NEAR(f.deceleration(), 0.9, 1e-15);  // frozen
  f.update({0.06, 0.0, 0.015, 0.0});
  f.update({0.05, 0.1, 0.02, 0.0});  // re-activation moving away: the floor a_min
  EXPECT_DOUBLE_EQ(f.deceleration(), 1e-3);
  EXPECT_EQ(parameter_of([] { ViabilityFormulation({0.005, 0.0, INFINITY, 1e-3}); }), "h_d");
  EXPECT_EQ(parameter_of([] { ViabilityFormulation({0.005, -1.0, 0.05, 1e-3}); }), "a_max");
  EXPECT_EQ(parameter_of([] { ViabilityFormulation({0.005, 0.0, 0.05, 0.0}); }), "a_min");
}

// Independent truth: a double integrator activated at (h_d, hd0) that brakes at the constant
// hdd_const = hd0^2 / (2 h_d) stops (hd = 0) exactly at h = 0 after t = 2 h_d / |hd0|. Driven
// by the row (hdd = hdd_min, held over each tick and integrated exactly) it must follow that
// parabola to O(dt): h stays >= 0 (the row keeps h+ >= 0), the deceleration is the estimate
// to within the one-tick-ahead correction a dt / 2 on the rate, and it stops at h = 0.
TEST(ViabilityFormulation, DistanceExtensionStopsADoubleIntegratorAtTheBound) {
  const double h_d = 0.04;
  const double hd0 = -0.4;
  const double a = hd0 * hd0 / (2.0 * h_d);  // 2 m/s^2
  const double t_stop = 2.0 * h_d / -hd0;    // 0.2 s
  for (const double dt : {1e-3, 1e-4}) {
    SCOPED_TRACE(dt);
    ViabilityFormulation f({dt, 0.0, h_d, 1e-3});
    double h = h_d;
    double hd = hd0;
    int k = 0;
    double min_h = h;
    for (; hd < 0.0 && k < 100000; ++k) {
      const RowBound row = f.update({h, hd, k * dt, 0.0});
      ASSERT_TRUE(row.active);
      if (k == 0) {
        EXPECT_TRUE(row.activated);
        EXPECT_NEAR(f.deceleration(), a, 1e-12);
      }
      const double hdd = row.hdd_min;
      h += dt * hd + 0.5 * dt * dt * hdd;
      hd += dt * hdd;
      min_h = std::min(min_h, h);
    }
    EXPECT_GE(min_h, -1e-15);
    EXPECT_LT(h, 2.0 * a * dt * dt + 1e-12) << "stopped above the bound";
    EXPECT_NEAR(k * dt, t_stop, 2.0 * dt);
  }
}

TEST(ExponentialCbfFormulation, FixedPoles) {
  ExponentialCbfFormulation f({2.0, 3.0, 0.5});
  EXPECT_FALSE(f.update({0.6, -1.0, 0.0, 0.0}).active);
  const RowBound row = f.update({0.1, -1.0, 0.005, 0.0});
  EXPECT_TRUE(row.activated);
  EXPECT_DOUBLE_EQ(row.kv, 5.0);
  EXPECT_DOUBLE_EQ(row.kp, 6.0);
  EXPECT_DOUBLE_EQ(row.hdd_min, 5.0 - 0.6);
  EXPECT_FALSE(f.update({0.09, -0.9, 0.01, 0.0}).activated);
  EXPECT_EQ(parameter_of([] { ExponentialCbfFormulation({0.0, 3.0}); }), "p1");
  EXPECT_EQ(parameter_of([] { ExponentialCbfFormulation({2.0, NAN}); }), "p2");
  EXPECT_EQ(parameter_of([] { ExponentialCbfFormulation({2.0, 3.0, 0.0}); }), "h_d");
}

}  // namespace
}  // namespace odilab::analysis
