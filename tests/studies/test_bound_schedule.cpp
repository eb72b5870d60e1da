#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "odilab/core/error.hpp"
#include "odilab/studies/bound_schedule.hpp"

namespace odilab::studies {
namespace {

TEST(BoundSchedule, DefaultIsZero) {
  const BoundSchedule b;
  EXPECT_EQ(b.kind(), BoundKind::Constant);
  EXPECT_EQ(b.at(3.0).value_m, 0.0);
  EXPECT_EQ(b.to_text(), "0");
}

TEST(BoundSchedule, ParsesAConstant) {
  const BoundSchedule b = BoundSchedule::parse(" -0.01 ");
  EXPECT_EQ(b.kind(), BoundKind::Constant);
  EXPECT_EQ(b.at(0.0).value_m, -0.01);
  EXPECT_EQ(b.at(100.0).rate_mps, 0.0);
}

TEST(BoundSchedule, PiecewiseLinearInterpolatesAndReportsTheSegmentSlope) {
  const BoundSchedule b = BoundSchedule::parse("1:0; 2:0.02, 4:-0.02");
  EXPECT_EQ(b.kind(), BoundKind::PiecewiseLinear);
  EXPECT_EQ(b.at(0.5).value_m, 0.0);  // before the first knot: its value, no rate
  EXPECT_EQ(b.at(0.5).rate_mps, 0.0);
  EXPECT_DOUBLE_EQ(b.at(1.5).value_m, 0.01);
  EXPECT_DOUBLE_EQ(b.at(1.5).rate_mps, 0.02);
  EXPECT_DOUBLE_EQ(b.at(2.0).value_m, 0.02);  // a knot starts the next segment
  EXPECT_DOUBLE_EQ(b.at(2.0).rate_mps, -0.02);
  EXPECT_DOUBLE_EQ(b.at(3.0).value_m, 0.0);
  EXPECT_EQ(b.at(5.0).value_m, -0.02);  // after the last knot
  EXPECT_EQ(b.at(5.0).rate_mps, 0.0);
  EXPECT_EQ(b.at(1.5).accel_mps2, 0.0);
  EXPECT_EQ(b.to_text(), "1:0;2:0.02;4:-0.02");
  EXPECT_EQ(BoundSchedule::parse(b.to_text()).to_text(), b.to_text());
}

TEST(BoundSchedule, SineHasItsDerivatives) {
  const BoundSchedule b = BoundSchedule::parse("sine:0.01:0.005:2");
  EXPECT_EQ(b.kind(), BoundKind::Sine);
  const double w = 2.0 * std::numbers::pi * 2.0;
  const double t = 0.1;
  EXPECT_DOUBLE_EQ(b.at(t).value_m, 0.01 + 0.005 * std::sin(w * t));
  EXPECT_DOUBLE_EQ(b.at(t).rate_mps, 0.005 * w * std::cos(w * t));
  EXPECT_DOUBLE_EQ(b.at(t).accel_mps2, -0.005 * w * w * std::sin(w * t));
  EXPECT_EQ(b.to_text(), "sine:0.01:0.005:2");
  // Finite differences agree with the reported rate.
  const double h = 1e-6;
  EXPECT_NEAR((b.at(t + h).value_m - b.at(t - h).value_m) / (2 * h), b.at(t).rate_mps, 1e-7);
}

TEST(BoundSchedule, RejectsMalformedTextNamingTheParameter) {
  for (const char* bad :
       {"", "  ", "abc", "0:0;0:1", "1:0;0.5:1", "sine:1:2", "sine:0:1:-1", "sine:0:1:x", "1:2:3",
        "0:0;;1:1", "nan", "inf", "0:nan", "1,2", "sinus:0:1:1", "0:0;1"}) {
    try {
      BoundSchedule::parse(bad, "--bound");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const core::InvalidInput& e) {
      EXPECT_EQ(e.parameter(), "--bound") << bad;
    }
  }
}

}  // namespace
}  // namespace odilab::studies
