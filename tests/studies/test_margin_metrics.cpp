// MarginAccumulator against the metrics of short sequences worked out by hand in the comments.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "odilab/studies/margin_metrics.hpp"

namespace odilab::studies {
namespace {

constexpr double kDt = 0.01;

TEST(MarginAccumulator, NothingObservedGivesTheEmptyMetrics) {
  const MarginMetrics m = MarginAccumulator().result(kDt);
  EXPECT_EQ(m.min_h, std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.max_violation, 0.0);
  EXPECT_EQ(m.time_in_violation_s, 0.0);
  EXPECT_EQ(m.chattering, 0.0);
  EXPECT_EQ(m.activations, 0);
}

TEST(MarginAccumulator, MarginsOfOneRow) {
  // h = 0.03, 0.01, -2e-6, -5e-7, 0.002, with s = h + 0.06 (a distance above delta_min):
  // min h = -2e-6, max violation 2e-6; one tick below -1e-6 (-5e-7 is inside the tolerance),
  // so time in violation = 1 dt; min s = 0.06 - 2e-6. An inter-tick minimum of -3e-6 lowers
  // min h but counts no tick.
  MarginAccumulator a;
  for (const double h : {0.03, 0.01, -2e-6, -5e-7, 0.002}) {
    a.observe(h, h + 0.06);
    a.end_tick();
  }
  EXPECT_FALSE(a.last_tick_violated());
  MarginMetrics m = a.result(kDt);
  EXPECT_EQ(m.min_h, -2e-6);
  EXPECT_EQ(m.max_violation, 2e-6);
  EXPECT_DOUBLE_EQ(m.time_in_violation_s, 0.01);
  EXPECT_DOUBLE_EQ(m.min_value, 0.06 - 2e-6);
  a.observe_minimum(-3e-6);
  m = a.result(kDt);
  EXPECT_EQ(m.min_h, -3e-6);
  EXPECT_DOUBLE_EQ(m.time_in_violation_s, 0.01);
}

TEST(MarginAccumulator, ChatteringCountsJumpsBetweenConsecutiveActiveTicksOnly) {
  // ticks:   0     1     2      3      4     5     6
  // active:  no    yes   yes    yes    no    yes   yes
  // u:       9     1     4      2      7     -1    3
  // activated at ticks 1 and 5. Jumps between consecutive active ticks: |4-1| + |2-4| (ticks
  // 1-3) + |3-(-1)| (ticks 5-6) = 3 + 2 + 4 = 9; active ticks 5; C = 9 / (5 dt) = 180.
  MarginAccumulator a;
  const bool active[] = {false, true, true, true, false, true, true};
  const bool activated[] = {false, true, false, false, false, true, false};
  const double u[] = {9, 1, 4, 2, 7, -1, 3};
  for (int k = 0; k < 7; ++k) {
    a.command(activated[k], active[k], u[k]);
  }
  const MarginMetrics m = a.result(kDt);
  EXPECT_EQ(m.activations, 2);
  EXPECT_EQ(m.active_ticks, 5);
  EXPECT_DOUBLE_EQ(m.chattering, 9.0 / (5 * kDt));
  EXPECT_DOUBLE_EQ(chattering_index(9.0, 5, kDt), 180.0);
  EXPECT_EQ(chattering_index(9.0, 0, kDt), 0.0);
}

TEST(MarginAccumulator, AGroupCountsATickViolatedByTwoRowsOnceAndSumsTheirCommands) {
  // Two rows over three ticks: row a h = -1e-3, 0.01, -2e-3; row b h = -1e-3, -1e-3, 0.01.
  // Ticks violated by some row: 0 (both), 1 (b), 2 (a): 3 ticks, although the rows count 2
  // each. Commands: a active at 0-2 with u = 0, 1, 3 (variation 3); b active at 1-2 with
  // u = 5, 4 (variation 1). Group: activations 2, active ticks 5, C = 4 / (5 dt).
  MarginAccumulator a, b, group;
  const double ha[] = {-1e-3, 0.01, -2e-3};
  const double hb[] = {-1e-3, -1e-3, 0.01};
  for (int k = 0; k < 3; ++k) {
    a.observe(ha[k], ha[k]);
    b.observe(hb[k], hb[k]);
    group.observe(ha[k], ha[k]);
    group.observe(hb[k], hb[k]);
    a.end_tick();
    b.end_tick();
    group.end_tick();
  }
  a.command(true, true, 0);
  a.command(false, true, 1);
  a.command(false, true, 3);
  b.command(false, false, 0);
  b.command(true, true, 5);
  b.command(false, true, 4);
  EXPECT_DOUBLE_EQ(a.result(kDt).time_in_violation_s, 0.02);
  EXPECT_DOUBLE_EQ(b.result(kDt).time_in_violation_s, 0.02);
  group.merge_commands(a);
  group.merge_commands(b);
  const MarginMetrics g = group.result(kDt);
  EXPECT_DOUBLE_EQ(g.time_in_violation_s, 0.03);
  EXPECT_EQ(g.min_h, -2e-3);
  EXPECT_EQ(g.activations, 2);
  EXPECT_EQ(g.active_ticks, 5);
  EXPECT_DOUBLE_EQ(g.chattering, 4.0 / (5 * kDt));
}

TEST(MarginAccumulator, RateJerkIsTheThirdDerivativeOfTheMarginOnACubicRate) {
  // hd(t) = c t^3 - v0, i.e. d^3h/dt^3 = 6 c t. The second difference hd_k - 2 hd_k-1 + hd_k-2
  // of a cubic is exactly 6 c t_k-1 dt^2, so each term is 6 c (k - 1) dt. The row is active
  // from tick 3 to tick K - 1 (terms k = 3 .. K - 1; ticks 0-2 inactive): the mean of
  // 6 c (k - 1) dt over k = 3 .. K - 1 is 6 c dt (2 + K - 2) / 2 = 6 c dt K / 2.
  const double c = 2.5;
  const double v0 = 0.3;
  const int K = 50;
  MarginAccumulator a;
  for (int k = 0; k < K; ++k) {
    const double t = k * kDt;
    a.observe_rate(c * t * t * t - v0);
    a.command(k == 3, k >= 3, 0.0);
  }
  const MarginMetrics m = a.result(kDt);
  EXPECT_NEAR(m.rate_jerk, 6.0 * c * kDt * K / 2.0, 1e-9);
  // Fewer than three rates observed: no term.
  MarginAccumulator b;
  b.observe_rate(0.1);
  b.observe_rate(0.2);
  b.command(true, true, 0.0);
  EXPECT_EQ(b.result(kDt).rate_jerk, 0.0);
}

TEST(MarginAccumulator, TimeToStopOfAConstantDecelerationAgainstTheClosedForm) {
  // A double integrator activated at tick 0 approaching at hd0 = -0.3 m/s, braking at
  // a = 0.9 m/s^2: hd(t) = hd0 + a t reaches -kStopRate at t* = (0.3 - 1e-3) / 0.9 = 0.3322 s,
  // i.e. at the first tick k with k dt >= t*: k = 34, 0.34 s.
  const double hd0 = -0.3;
  const double a_dec = 0.9;
  MarginAccumulator a;
  for (int k = 0; k < 60; ++k) {
    a.observe_rate(std::min(hd0 + a_dec * k * kDt, 0.0));
    a.command(k == 0, true, 0.0);
  }
  const double t_star = (-hd0 - kStopRate) / a_dec;
  EXPECT_NEAR(a.result(kDt).time_to_stop_s, std::ceil(t_star / kDt) * kDt, 1e-12);
  EXPECT_NEAR(a.result(kDt).time_to_stop_s, 0.34, 1e-12);

  // Still approaching when the run ends: +infinity, for the row and for a group holding it.
  MarginAccumulator open;
  for (int k = 0; k < 5; ++k) {
    open.observe_rate(-0.2);
    open.command(k == 0, true, 0.0);
  }
  EXPECT_EQ(open.result(kDt).time_to_stop_s, std::numeric_limits<double>::infinity());
  // Activated moving away (hd >= -kStopRate): nothing to stop, 0.
  MarginAccumulator away;
  away.observe_rate(0.01);
  away.command(true, true, 0.0);
  EXPECT_EQ(away.result(kDt).time_to_stop_s, 0.0);

  MarginAccumulator group;
  group.merge_commands(a);
  group.merge_commands(away);
  EXPECT_NEAR(group.result(kDt).time_to_stop_s, 0.34, 1e-12);  // the longest of the rows
  group.merge_commands(open);
  EXPECT_EQ(group.result(kDt).time_to_stop_s, std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace odilab::studies
