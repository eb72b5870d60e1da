// Eqs. 28-30 and the domain of the nonlinear gains.

#include "odilab/analysis/nonlinear_gains.hpp"
#include "odilab/core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace odilab::analysis {
namespace {

TEST(NonlinearGains, Equations28And29) {
  const NonlinearGains g{{7.2, 6.44}, 12.5, 25.0, 0.04};
  EXPECT_DOUBLE_EQ(g.kp_eq(0.02), 7.2 * (1.0 + 12.5 * 0.02));
  EXPECT_DOUBLE_EQ(g.kv_eq(0.02), 6.44 * (1.0 + 25.0 * 0.02));
  EXPECT_DOUBLE_EQ(g.kp_eq(0.0), 7.2 * 1.5);
  EXPECT_DOUBLE_EQ(g.kv_eq(-0.01), 6.44 * (1.0 + 25.0 * 0.05));  // keeps growing when violated
  EXPECT_DOUBLE_EQ(g.kp_eq(0.04), 7.2);
}

TEST(NonlinearGains, HeldAtBaseAboveMargin) {
  const NonlinearGains g{{7.2, 6.44}, 12.5, 25.0, 0.04};
  for (double h : {0.05, 0.2, 1e3}) {  // the raw formula would give Kp <= 0 beyond h = 0.12
    EXPECT_DOUBLE_EQ(g.kp_eq(h), 7.2);
    EXPECT_DOUBLE_EQ(g.kv_eq(h), 6.44);
  }
}

TEST(NonlinearGains, Equation30Identity) {
  std::mt19937_64 rng(30);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const double kp = 1.0 + 100.0 * u(rng);
    const double xi = 1.0 + 3.0 * u(rng);
    const NonlinearGains g{{kp, 2.0 * xi * std::sqrt(kp)}, 50.0 * u(rng), 50.0 * u(rng), 0.04};
    const double h = -0.02 + 0.1 * u(rng);
    const double identity = g.kv_eq(h) / (2.0 * std::sqrt(g.kp_eq(h)));
    EXPECT_NEAR(g.xi_eq(h), identity, 1e-13 * identity);
  }
}

TEST(NonlinearGains, LinearWhenDensitiesAreZero) {
  const NonlinearGains g{{4.0, 5.0}};
  EXPECT_TRUE(g.is_linear());
  EXPECT_DOUBLE_EQ(g.kp_eq(-3.0), 4.0);
  EXPECT_DOUBLE_EQ(g.kv_eq(-3.0), 5.0);
}

TEST(NonlinearGains, Validation) {
  const auto parameter_of = [](const NonlinearGains& g) {
    try {
      require_valid(g);
    } catch (const core::InvalidInput& e) {
      return e.parameter();
    }
    return std::string("none");
  };
  EXPECT_EQ(parameter_of({{4.0, 5.0}, 1.0, 1.0, 0.04}), "none");
  EXPECT_EQ(parameter_of({{4.0, 5.0}, -1.0, 1.0, 0.04}), "phi_p");
  EXPECT_EQ(parameter_of({{4.0, 5.0}, 1.0, NAN, 0.04}), "phi_v");
  EXPECT_EQ(parameter_of({{4.0, 5.0}, 1.0, 1.0, -0.04}), "h_d");
  EXPECT_EQ(parameter_of({{0.0, 5.0}, 1.0, 1.0, 0.04}), "kp");
}

}  // namespace
}  // namespace odilab::analysis
