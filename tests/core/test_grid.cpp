#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "odilab/core/error.hpp"
#include "odilab/core/grid.hpp"

namespace odilab::core {
namespace {

TEST(ParseRange, SingleValueAndList) {
  EXPECT_EQ(parse_range("h0", "0.04"), std::vector<double>{0.04});
  EXPECT_EQ(parse_range("h0", " 3, 1 ,2 "), (std::vector<double>{3.0, 1.0, 2.0}));
  EXPECT_EQ(parse_range("h0", "+1e-3"), std::vector<double>{1e-3});
}

TEST(ParseRange, LinearRangeIsInclusiveAndExactAtEnds) {
  const auto v = parse_range("xi", "1:2:11");
  ASSERT_EQ(v.size(), 11U);
  EXPECT_EQ(v.front(), 1.0);
  EXPECT_EQ(v.back(), 2.0);
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_NEAR(v[i], 1.0 + 0.1 * static_cast<double>(i), 1e-15);
  }
  EXPECT_EQ(parse_range("xi", "-0.5:-0.5:1"), std::vector<double>{-0.5});
  // Descending ranges are allowed.
  EXPECT_EQ(parse_range("xi", "1:0:3"), (std::vector<double>{1.0, 0.5, 0.0}));
}

TEST(ParseRange, LogRange) {
  const auto v = parse_range("dt", "1e-3:1e-1:3log");
  ASSERT_EQ(v.size(), 3U);
  EXPECT_EQ(v[0], 1e-3);
  EXPECT_NEAR(v[1], 1e-2, 1e-17);
  EXPECT_EQ(v[2], 1e-1);
}

TEST(ParseRange, MalformedInputNamesTheParameter) {
  for (const char* bad :
       {"",      " ",      "a",        "1:2",         "1:2:0",   "1:2:1", "1:2:3:4",
        "1,,2",  "1,",     ",1",       "nan",         "inf",     "-inf",  "1e400",
        "1:2:x", "1:2:-3", "0:1:3log", "1:2:3 log x", "1,2:3:4", "0x10",  "1:2:2.5"}) {
    try {
      parse_range("hd0", bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InvalidInput& e) {
      EXPECT_EQ(e.parameter(), "hd0") << bad;
      EXPECT_NE(std::string(e.what()).find("hd0"), std::string::npos);
    }
  }
}

TEST(ParseBool, OnesZerosAndTheirSpellings) {
  for (const char* yes : {"1", "true", "1.0"}) {
    EXPECT_TRUE(parse_bool("torque_limits", yes)) << yes;
  }
  for (const char* no : {"0", "false", "0.0"}) {
    EXPECT_FALSE(parse_bool("torque_limits", no)) << no;
  }
  for (const char* bad : {"", "2", "yes", "True", " 1", "1e0", "nan"}) {
    try {
      parse_bool("torque_limits", bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InvalidInput& e) {
      EXPECT_EQ(e.parameter(), "torque_limits") << bad;
      EXPECT_NE(std::string(e.what()).find("0, 1, true or false"), std::string::npos) << bad;
    }
  }
}

TEST(Grid, RowMajorStableOrder) {
  Grid g;
  g.add_axis("a", {1, 2});
  g.add_axis("b", {10, 20, 30});
  ASSERT_EQ(g.size(), 6U);
  std::vector<double> p(2);
  const std::vector<std::vector<double>> expected = {{1, 10}, {1, 20}, {1, 30},
                                                     {2, 10}, {2, 20}, {2, 30}};
  for (std::size_t i = 0; i < g.size(); ++i) {
    g.point(i, p);
    EXPECT_EQ(p, expected[i]);
  }
  EXPECT_EQ(g.axis_index("b"), 1U);
  EXPECT_THROW(g.point(6, p), std::out_of_range);
}

TEST(Grid, RejectsEmptyAndOversizedAxes) {
  Grid g;
  EXPECT_THROW(g.add_axis("a", {}), InvalidInput);
  g.max_points = 100;
  g.add_axis("a", std::vector<double>(10, 0.0));
  EXPECT_THROW(g.add_axis("b", std::vector<double>(11, 0.0)), InvalidInput);
  EXPECT_EQ(g.size(), 10U);
}

}  // namespace
}  // namespace odilab::core
