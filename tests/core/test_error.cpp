#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "odilab/core/error.hpp"

namespace odilab::core {
namespace {

TEST(InvalidInput, MessageNamesParameterValueAndRange) {
  const InvalidInput e("xi", "0.5", "xi >= 1");
  EXPECT_STREQ(e.what(), "invalid xi = 0.5: allowed xi >= 1");
  EXPECT_EQ(e.parameter(), "xi");
  EXPECT_EQ(e.value(), "0.5");
  EXPECT_EQ(e.allowed(), "xi >= 1");
}

TEST(InvalidInput, RangeChecks) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(require_in_range("h_d", 0.04, 0.0, inf));
  try {
    require_in_range("h_d", -0.1, 0.0, inf);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "invalid h_d = -0.1: allowed h_d >= 0");
  }
  try {
    require_in_range("dt", 2.0, 1e-6, 1.0);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(), "invalid dt = 2: allowed 1e-06 <= dt <= 1");
  }
  EXPECT_THROW(require_in_range("x", std::nan(""), -inf, inf), InvalidInput);
  EXPECT_THROW(require_finite("x", inf), InvalidInput);
  EXPECT_THROW(require_positive("kp", 0.0), InvalidInput);
  EXPECT_NO_THROW(require_positive("kp", 1e-300));
}

}  // namespace
}  // namespace odilab::core
