// The exact viability predicate against brute-force minima, and its boundary cases.

#include "odilab/analysis/saturated_ode.hpp"
#include "odilab/core/error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace odilab::analysis {
namespace {

const Gains kOver{4.0, 5.0};      // poles -1 and -4, exactly representable
const Gains kCritical{4.0, 4.0};  // double pole -2
const Gains kUnder{4.0, 2.0};     // xi = 0.5

TEST(Viability, BoundaryCasesAreDeliberate) {
  for (const Gains& g : {kOver, kCritical, kUnder}) {
    EXPECT_TRUE(is_viable(g, 0.0, 0.0));  // y == 0
    EXPECT_FALSE(is_viable(g, 0.0, -1e-300));
    EXPECT_FALSE(is_viable(g, -1e-300, 0.0));
    EXPECT_FALSE(is_viable(g, -1.0, 100.0));  // starts violated
  }
  EXPECT_TRUE(is_viable(kOver, 0.0, 1.0));    // leaves zero upwards, never returns below
  EXPECT_FALSE(is_viable(kUnder, 0.0, 1.0));  // oscillates through zero
  EXPECT_FALSE(is_viable(kUnder, 1.0, 0.0));
  // Tight state hd0 = lambda_2 h0: y = h0 exp(lambda_2 t) > 0: viable; just below: not.
  EXPECT_TRUE(is_viable(kOver, 1.0, -4.0));
  EXPECT_FALSE(is_viable(kOver, 1.0, std::nextafter(-4.0, -5.0)));
  EXPECT_TRUE(is_viable(kCritical, 0.5, -1.0));
  EXPECT_FALSE(is_viable(kCritical, 0.5, std::nextafter(-1.0, -2.0)));
}

TEST(Viability, ClassifierMatchesFreeFunctionAndHandlesNan) {
  const ViabilityClassifier classify(kOver);
  EXPECT_DOUBLE_EQ(classify.lambda_2(), -4.0);
  EXPECT_DOUBLE_EQ(classify.margin(1.0, -3.0), 1.0);
  EXPECT_FALSE(classify(std::nan(""), 0.0));
  EXPECT_FALSE(classify(1.0, std::nan("")));
  EXPECT_THROW((void)is_viable(kOver, std::nan(""), 0.0), core::InvalidInput);
  EXPECT_TRUE(std::isnan(ViabilityClassifier(kUnder).lambda_2()));
}

// Brute force: min of the closed form over a dense grid long enough for the slow pole to decay.
double grid_minimum(const SaturatedOde& ode, double horizon, int points) {
  double m = ode.h0();
  for (int k = 1; k <= points; ++k) {
    m = std::min(m, ode.y(horizon * k / points));
  }
  return m;
}

TEST(Viability, AgreesWithBruteForceOnRandomStatesAndGains) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> log_kp(0.0, 3.0);
  std::uniform_real_distribution<double> xi_dist(0.2, 4.0);
  std::uniform_real_distribution<double> h_dist(-0.1, 0.3);
  std::uniform_real_distribution<double> hd_dist(-3.0, 3.0);
  std::uniform_int_distribution<int> special(0, 9);
  int checked = 0;
  int skipped = 0;
  int viable_count = 0;
  for (int i = 0; i < 4000; ++i) {
    const double kp = std::pow(10.0, log_kp(rng));
    const int kind = special(rng);
    const double xi = kind == 0 ? 1.0 : xi_dist(rng);
    const Gains g = gains_from_kp_xi(kp, xi);
    const double h0 = kind == 1 ? 0.0 : h_dist(rng);
    const double hd0 = kind == 2 ? 0.0 : hd_dist(rng);
    const SaturatedOde ode(g, h0, hd0);
    const Poles p = poles(g);
    // Skip states within 1% (relative) of the boundary: their zero crossing comes so late
    // (t ~ h0 / |hd0 - lambda_2 h0|) that y underflows before a finite grid can see its sign.
    // The exact ties are tested in BoundaryCasesAreDeliberate.
    if (p.regime != DampingRegime::Underdamped &&
        std::abs(hd0 - p.lambda_2.real() * h0) < 1e-2 * (std::abs(hd0) + std::abs(h0) * g.kv)) {
      ++skipped;
      continue;
    }
    const double slow = std::abs(p.lambda_1.real());
    const double w = std::abs(p.lambda_1.imag());
    // Crossings of non-skipped states come before 100 / |lambda_1|; underdamped ones within a
    // period.
    const double horizon = std::max(200.0 / slow, w > 0.0 ? 4.0 * 3.14159 / w : 0.0);
    const bool brute = grid_minimum(ode, horizon, 20000) >= 0.0;
    const bool exact = is_viable(g, h0, hd0);
    EXPECT_EQ(exact, brute) << "kp " << kp << " xi " << xi << " h0 " << h0 << " hd0 " << hd0;
    viable_count += exact ? 1 : 0;
    ++checked;
  }
  EXPECT_GT(checked, 3800);
  EXPECT_LT(skipped, 200);
  EXPECT_GT(viable_count, 400);  // both outcomes well represented
  EXPECT_LT(viable_count, checked - 400);
}

}  // namespace
}  // namespace odilab::analysis
