#include <gtest/gtest.h>

#include <cmath>

#include "odilab/core/error.hpp"
#include "odilab/studies/verify.hpp"

namespace odilab::studies {
namespace {

VerifySettings settings_for(std::vector<double> xi, int cases) {
  VerifySettings s;
  s.xi = std::move(xi);
  s.cases = cases;
  s.seed = 3;
  return s;
}

TEST(Verify, LinearLemmaHoldsForXiAtLeastOne) {
  for (double xi : {1.0, 1.2, 2.0}) {
    const VerifyResult r = run_verify_check(VerifyCheck::Linear, settings_for({xi}, 30));
    EXPECT_EQ(r.cases, 30);
    EXPECT_EQ(r.violations, 0) << "xi " << xi << ": worst margin " << r.worst_margin_m;
    EXPECT_GT(r.worst_margin_m, -1e-9);
    for (const VerifyCase& row : r.rows) {
      EXPECT_TRUE(row.must_hold);
    }
  }
}

TEST(Verify, LinearLemmaFailsForXiBelowOne) {
  const VerifyResult r = run_verify_check(VerifyCheck::Linear, settings_for({0.7}, 30));
  EXPECT_GT(r.violations, 0);
  EXPECT_LT(r.worst_margin_m, -1e-6);
  EXPECT_EQ(r.must_hold_violations, 0);  // xi < 1 is not claimed to hold
}

TEST(Verify, NonlinearGainsSameVerdicts) {
  const VerifyResult holds =
      run_verify_check(VerifyCheck::Nonlinear, settings_for({1.0, 1.2, 2.0}, 15));
  EXPECT_EQ(holds.violations, 0) << holds.worst_margin_m;
  const VerifyResult fails = run_verify_check(VerifyCheck::Nonlinear, settings_for({0.7}, 30));
  EXPECT_GT(fails.violations, 0);
}

TEST(Verify, IsDeterministicAndCoversEverySignalKind) {
  const VerifySettings s = settings_for({1.0}, 6);
  const VerifyResult a = run_verify_check(VerifyCheck::Linear, s);
  const VerifyResult b = run_verify_check(VerifyCheck::Linear, s);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  std::string ta;
  std::string tb;
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    append_verify_line(ta, a.rows[i]);
    append_verify_line(tb, b.rows[i]);
  }
  EXPECT_EQ(ta, tb);
  EXPECT_EQ(a.rows[0].signal, "pulse");
  EXPECT_EQ(a.rows[1].signal, "pulses");
  EXPECT_EQ(a.rows[2].signal, "smooth");
}

TEST(Verify, ClosedLoopChecksRunAndReportPerCase) {
  VerifySettings s = settings_for({1.0, 0.7}, 2);
  s.dt = {0.005, 0.02};
  s.noise_sigma = {1e-4};
  for (VerifyCheck c : {VerifyCheck::Sampled, VerifyCheck::Noisy, VerifyCheck::VaryingBound}) {
    const VerifyResult r = run_verify_check(c, s);
    EXPECT_EQ(r.cases, verify_case_count(c, s)) << to_string(c);
    EXPECT_EQ(static_cast<long>(r.rows.size()), r.cases);
    EXPECT_TRUE(r.completed);
    for (const VerifyCase& row : r.rows) {
      EXPECT_FALSE(row.must_hold);
      EXPECT_GT(row.dt_s, 0.0);
      EXPECT_FALSE(std::isnan(row.margin_m));
    }
  }
}

TEST(Verify, SampledLoopStaysAboveTheBoundAtFineSteps) {
  VerifySettings s = settings_for({1.0, 1.2, 2.0}, 1);
  s.dt = {0.001};
  const VerifyResult r = run_verify_check(VerifyCheck::Sampled, s);
  EXPECT_GT(r.worst_min_h_m, -1e-9);
}

TEST(Verify, ParsesCheckNamesAndRejectsBadSettings) {
  for (VerifyCheck c : all_verify_checks()) {
    EXPECT_EQ(parse_verify_check(to_string(c)), c);
  }
  EXPECT_THROW(parse_verify_check("everything"), core::InvalidInput);
  VerifySettings s;
  s.xi = {};
  EXPECT_THROW(require_valid(s), core::InvalidInput);
  s = {};
  s.cases = 0;
  EXPECT_THROW(require_valid(s), core::InvalidInput);
  s = {};
  s.dt = {1.0};
  EXPECT_THROW(require_valid(s), core::InvalidInput);
  EXPECT_EQ(verify_columns().size(), 18U);
}

}  // namespace
}  // namespace odilab::studies
