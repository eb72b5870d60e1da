#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "odilab/core/error.hpp"
#include "odilab/plants/double_integrator.hpp"

namespace odilab::plants {
namespace {

TEST(ZohStep, MatchesTheClosedFormByHand) {
  // x = 1 + 2 * 0.5 + 0.5 * 4 * 0.25 = 2.5, xd = 2 + 4 * 0.5 = 4.
  const DoubleIntegratorState s = zoh_step({1.0, 2.0}, 4.0, 0.5);
  EXPECT_DOUBLE_EQ(s.x_m, 2.5);
  EXPECT_DOUBLE_EQ(s.xd_mps, 4.0);
}

TEST(Stepping, ParsesItsNamesAndRejectsOthers) {
  for (Stepping s :
       {Stepping::Exact, Stepping::CvodeAdams, Stepping::CvodeBdf, Stepping::ArkodeErk}) {
    EXPECT_EQ(parse_stepping(to_string(s)), s);
  }
  try {
    parse_stepping("rk4", "--stepping");
    FAIL() << "no exception";
  } catch (const core::InvalidInput& e) {
    EXPECT_EQ(e.parameter(), "--stepping");
    EXPECT_EQ(e.value(), "rk4");
  }
}

/// A held input that changes every tick, as a controller would send.
double input(long k) {
  return 5.0 * std::sin(0.07 * static_cast<double>(k));
}

class SundialsStepping : public ::testing::TestWithParam<Stepping> {};

TEST_P(SundialsStepping, AgreesWithExactStepping) {
  core::IntegratorSettings settings;
  settings.rtol = 1e-10;
  settings.atol = 1e-12;
  DoubleIntegrator exact(Stepping::Exact);
  DoubleIntegrator numeric(GetParam(), settings);
  exact.reset(0.0, {0.1, -0.3});
  numeric.reset(0.0, {0.1, -0.3});
  constexpr double dt = 0.005;
  double worst_x = 0.0;
  double worst_xd = 0.0;
  double largest_x = 0.0;
  for (long k = 0; k < 1000; ++k) {
    const double t_next = static_cast<double>(k + 1) * dt;
    ASSERT_TRUE(exact.step_to(t_next, input(k)));
    ASSERT_TRUE(numeric.step_to(t_next, input(k))) << numeric.message();
    EXPECT_EQ(numeric.time(), t_next);
    largest_x = std::max(largest_x, std::abs(exact.state().x_m));
    worst_x = std::max(worst_x, std::abs(exact.state().x_m - numeric.state().x_m));
    worst_xd = std::max(worst_xd, std::abs(exact.state().xd_mps - numeric.state().xd_mps));
  }
  // Each tick is integrated to the local tolerance rtol |x| + atol; over 1000 restarted ticks the
  // errors add up, so the agreement allowed is 1000 ticks x 10 x the local tolerance (a few
  // 1e-7 m here), and it must not be exact (then the test would compare nothing).
  const double tolerance = 1000 * 10 * (settings.rtol * std::max(1.0, largest_x) + settings.atol);
  EXPECT_LT(worst_x, tolerance);
  EXPECT_LT(worst_xd, tolerance);
  EXPECT_LT(tolerance, 1e-5);
  EXPECT_GT(numeric.counters().steps, 1000);
  EXPECT_EQ(exact.counters().steps, 0);
}

INSTANTIATE_TEST_SUITE_P(AllMethods, SundialsStepping,
                         ::testing::Values(Stepping::CvodeAdams, Stepping::CvodeBdf,
                                           Stepping::ArkodeErk),
                         [](const auto& param_info) {
                           std::string name(to_string(param_info.param));
                           std::erase(name, '-');
                           return name;
                         });

TEST(DoubleIntegrator, SurvivesAMove) {
  DoubleIntegrator a(Stepping::CvodeAdams);
  a.reset(0.0, {0.0, 1.0});
  DoubleIntegrator b(std::move(a));
  ASSERT_TRUE(b.step_to(0.5, 2.0));
  EXPECT_NEAR(b.state().x_m, 0.5 + 0.25, 1e-7);
  EXPECT_NEAR(b.state().xd_mps, 2.0, 1e-7);
}

TEST(DoubleIntegrator, RejectsBadCalls) {
  DoubleIntegrator p;
  EXPECT_THROW(p.reset(0.0, {NAN, 0.0}), core::InvalidInput);
  p.reset(1.0, {0.0, 0.0});
  EXPECT_THROW(p.step_to(0.5, 0.0), std::invalid_argument);
  EXPECT_THROW(p.step_to(2.0, INFINITY), std::invalid_argument);
}

}  // namespace
}  // namespace odilab::plants
