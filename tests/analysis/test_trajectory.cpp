// Numerical trajectories of the (nonlinear) saturated ODE.

#include "odilab/analysis/saturated_ode.hpp"
#include "odilab/analysis/trajectory.hpp"
#include "odilab/core/error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace odilab::analysis {
namespace {

core::IntegratorSettings tight(core::IntegratorMethod method) {
  core::IntegratorSettings s;
  s.method = method;
  s.rtol = 1e-11;
  s.atol = 1e-14;
  return s;
}

TEST(SampleCount, IncludesEndDespiteRounding) {
  EXPECT_EQ(sample_count(3.0, 0.1), 31);
  EXPECT_EQ(sample_count(1.0, 0.3), 4);
  EXPECT_EQ(sample_count(0.0, 0.1), 1);
  EXPECT_THROW((void)sample_count(1.0, 0.0), core::InvalidInput);
  EXPECT_THROW((void)sample_count(-1.0, 0.1), core::InvalidInput);
  EXPECT_THROW((void)sample_count(1e3, 1e-9), core::InvalidInput);
}

TEST(ClosedFormTrajectory, SamplesTheClosedForm) {
  const Gains g{4.0, 5.0};
  const auto samples = closed_form_trajectory(g, 0.04, -0.2, 1.0, 0.01);
  ASSERT_EQ(samples.size(), 101u);
  const SaturatedOde ode(g, 0.04, -0.2);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_DOUBLE_EQ(samples[k].t_s, 0.01 * static_cast<double>(k));
    EXPECT_DOUBLE_EQ(samples[k].h_m, ode.y(samples[k].t_s));
    EXPECT_NEAR(samples[k].hdd_mps2, -g.kv * samples[k].hd_mps - g.kp * samples[k].h_m, 1e-13);
  }
}

TEST(TrajectoryIntegrator, LinearGainsEqualClosedForm) {
  for (double xi : {0.5, 1.0, 1.5}) {
    const Gains g = gains_from_kp_xi(30.0, xi);
    TrajectoryIntegrator integrator({g, 0.0, 0.0, 0.04}, tight(core::IntegratorMethod::CvodeAdams));
    const SampledTrajectory numeric = integrator.sample(0.04, -0.3, 3.0, 0.01);
    ASSERT_TRUE(numeric.completed);
    const auto exact = closed_form_trajectory(g, 0.04, -0.3, 3.0, 0.01);
    ASSERT_EQ(numeric.samples.size(), exact.size());
    for (std::size_t k = 0; k < exact.size(); ++k) {
      EXPECT_NEAR(numeric.samples[k].h_m, exact[k].h_m, 1e-10);
      EXPECT_NEAR(numeric.samples[k].hd_mps, exact[k].hd_mps, 1e-9);
    }
    EXPECT_GT(numeric.counters.rhs_evals, 0);
  }
}

TEST(TrajectoryIntegrator, LinearMinimumEqualsClosedFormMinimum) {
  const Gains g = gains_from_kp_xi(30.0, 1.3);
  const SaturatedOde ode(g, 0.04, -0.5);  // not viable: interior minimum below zero
  const Minimum exact = ode.minimum();
  ASSERT_EQ(exact.kind, MinimumKind::Interior);
  const NumericalMinimum m = numerical_minimum({g, 0.0, 0.0, 0.04}, 0.04, -0.5, 3.0,
                                               tight(core::IntegratorMethod::CvodeBdf));
  ASSERT_TRUE(m.completed);
  EXPECT_EQ(m.location, MinimumLocation::Interior);
  EXPECT_NEAR(m.t_s, exact.t_s, 1e-6);
  EXPECT_NEAR(m.value_m, exact.value_m, 1e-10);
  EXPECT_FALSE(m.viable);
  EXPECT_NEAR(m.h_end_m, ode.y(3.0), 1e-10);
  EXPECT_GT(m.counters.event_evals, 0);
}

TEST(TrajectoryIntegrator, MinimumLocations) {
  const NonlinearGains g{gains_from_kp_xi(30.0, 1.3), 12.5, 12.5, 0.04};
  TrajectoryIntegrator integrator(g);
  const NumericalMinimum start = integrator.minimum(-0.01, 0.5, 3.0);  // recovering upwards
  EXPECT_EQ(start.location, MinimumLocation::Start);
  EXPECT_EQ(start.value_m, -0.01);
  EXPECT_FALSE(start.viable);
  const NumericalMinimum end = integrator.minimum(0.04, -0.1, 0.05);  // still falling
  EXPECT_EQ(end.location, MinimumLocation::End);
  EXPECT_DOUBLE_EQ(end.t_s, 0.05);
  EXPECT_EQ(end.value_m, end.h_end_m);
  EXPECT_TRUE(end.viable);
  EXPECT_THROW((void)integrator.minimum(0.04, -0.1, 0.0), core::InvalidInput);
}

TEST(TrajectoryIntegrator, NonlinearMinimumAgreesWithDenseSamplingAndOtherMethods) {
  // Paper collision parameters: h_d = 0.04 m, xi = 1.2, phi_p = phi_v = 0.5 / h_d; a state too
  // fast for the base gains, so the nonlinear gains decide.
  const NonlinearGains g{gains_from_kp_xi(20.0, 1.2), 12.5, 12.5, 0.04};
  const double h0 = 0.04;
  const double hd0 = -0.6;
  TrajectoryIntegrator adams(g, tight(core::IntegratorMethod::CvodeAdams));
  const NumericalMinimum m = adams.minimum(h0, hd0, 3.0);
  ASSERT_TRUE(m.completed);
  ASSERT_EQ(m.location, MinimumLocation::Interior);

  const SampledTrajectory dense = adams.sample(h0, hd0, 3.0, 1e-5);
  ASSERT_TRUE(dense.completed);
  double dense_min = h0;
  double dense_t = 0.0;
  for (const TrajectorySample& s : dense.samples) {
    if (s.h_m < dense_min) {
      dense_min = s.h_m;
      dense_t = s.t_s;
    }
  }
  EXPECT_LE(m.value_m, dense_min + 1e-12);
  EXPECT_NEAR(m.value_m, dense_min, 1e-9);
  EXPECT_NEAR(m.t_s, dense_t, 2e-5);

  for (core::IntegratorMethod method :
       {core::IntegratorMethod::CvodeBdf, core::IntegratorMethod::ArkodeErk}) {
    const NumericalMinimum other = numerical_minimum(g, h0, hd0, 3.0, tight(method));
    EXPECT_NEAR(other.value_m, m.value_m, 1e-9) << core::to_string(method);
    EXPECT_NEAR(other.t_s, m.t_s, 1e-6) << core::to_string(method);
  }
  // The nonlinear gains raise the minimum compared with the base linear gains.
  EXPECT_GT(m.value_m, SaturatedOde(g.base, h0, hd0).minimum().value_m);
}

}  // namespace
}  // namespace odilab::analysis
