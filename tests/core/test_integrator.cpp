// Tests of odilab::core::Integrator against closed-form solutions, for every method.

#include "../support/command_lines.hpp"
#include "odilab/core/error.hpp"
#include "odilab/core/integrator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace odilab::core {
namespace {

using Eigen::VectorXd;
using ConstRef = const Eigen::Ref<const VectorXd>&;
using Ref = Eigen::Ref<VectorXd>;

constexpr std::array kMethods = {IntegratorMethod::CvodeAdams, IntegratorMethod::CvodeBdf,
                                 IntegratorMethod::ArkodeErk, IntegratorMethod::ArkodeDirk};

IntegratorSettings tight(IntegratorMethod method) {
  IntegratorSettings s;
  s.method = method;
  s.rtol = 1e-10;
  s.atol = 1e-12;
  return s;
}

/// x'' + 2 zeta omega x' + omega^2 x = 0 as a first-order system (x, x').
RhsFunction damped_oscillator(double omega, double zeta) {
  return [omega, zeta](double, ConstRef x, Ref xdot) {
    xdot[0] = x[1];
    xdot[1] = -2.0 * zeta * omega * x[1] - omega * omega * x[0];
    return 0;
  };
}

/// Closed form of the underdamped oscillator (zeta < 1) from (x0, v0) at t = 0.
Eigen::Vector2d damped_oscillator_solution(double omega, double zeta, double x0, double v0,
                                           double t) {
  const double sigma = zeta * omega;
  const double omega_d = omega * std::sqrt(1.0 - zeta * zeta);
  const double a = x0;
  const double b = (v0 + sigma * x0) / omega_d;
  const double c = std::cos(omega_d * t);
  const double s = std::sin(omega_d * t);
  const double e = std::exp(-sigma * t);
  return {e * (a * c + b * s),
          e * ((-sigma * a + omega_d * b) * c + (-sigma * b - omega_d * a) * s)};
}

class IntegratorMethodTest : public ::testing::TestWithParam<IntegratorMethod> {};

INSTANTIATE_TEST_SUITE_P(AllMethods, IntegratorMethodTest, ::testing::ValuesIn(kMethods),
                         [](const ::testing::TestParamInfo<IntegratorMethod>& param) {
                           std::string name(to_string(param.param));
                           std::erase(name, '-');
                           return name;
                         });

TEST_P(IntegratorMethodTest, HarmonicOscillatorMatchesClosedForm) {
  const double omega = 2.0;
  Integrator integrator(2, damped_oscillator(omega, 0.0), tight(GetParam()));
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  for (const double t : {0.5, 1.7, 5.0, 10.0}) {
    ASSERT_EQ(integrator.advance_to(t), AdvanceStatus::ReachedStopTime) << integrator.message();
    // Amplitude 1 in x and omega in x': scale the error by the amplitude of each component.
    EXPECT_NEAR(integrator.state()[0], std::cos(omega * t), 1e-7);
    EXPECT_NEAR(integrator.state()[1], -omega * std::sin(omega * t), 1e-7 * omega);
  }
}

TEST_P(IntegratorMethodTest, DampedOscillatorMatchesClosedForm) {
  const double omega = 3.0;
  const double zeta = 0.2;
  Integrator integrator(2, damped_oscillator(omega, zeta), tight(GetParam()));
  integrator.reset(0.0, Eigen::Vector2d(0.5, 1.0));
  for (const double t : {0.3, 1.0, 2.5, 4.0}) {
    ASSERT_EQ(integrator.advance_to(t), AdvanceStatus::ReachedStopTime) << integrator.message();
    const Eigen::Vector2d expected = damped_oscillator_solution(omega, zeta, 0.5, 1.0, t);
    // Relative to the envelope of the motion, which decays as exp(-zeta omega t).
    const double scale = std::exp(-zeta * omega * t);
    EXPECT_NEAR(integrator.state()[0], expected[0], 1e-7 * scale) << "t = " << t;
    EXPECT_NEAR(integrator.state()[1], expected[1], 1e-7 * omega * scale) << "t = " << t;
  }
}

TEST_P(IntegratorMethodTest, StopsExactlyAtStopTime) {
  Integrator integrator(2, damped_oscillator(5.0, 0.1), IntegratorSettings{GetParam()});
  integrator.reset(0.1, Eigen::Vector2d(1.0, 0.0));
  for (const double t : {0.1 + 1e-3, 0.3333333333333333, 1.0 / 7.0 + 1.0, 2.718281828459045}) {
    ASSERT_EQ(integrator.advance_to(t), AdvanceStatus::ReachedStopTime);
    EXPECT_EQ(integrator.time(), t);
  }
  // A zero-length interval is a no-op.
  EXPECT_EQ(integrator.advance_to(integrator.time()), AdvanceStatus::ReachedStopTime);
}

// h'' = u_k on [t_k, t_{k+1}], t_k = k dt, with u_k held (zero-order hold) and changed every
// tick through reset(). The exact solution is piecewise quadratic:
// h_{k+1} = h_k + v_k dt + u_k dt^2 / 2, v_{k+1} = v_k + u_k dt.
TEST_P(IntegratorMethodTest, ZeroOrderHoldDoubleIntegratorIsExactPerTick) {
  const double dt = 0.005;
  double u = 0.0;
  Integrator integrator(
      2,
      [&u](double, ConstRef x, Ref xdot) {
        xdot[0] = x[1];
        xdot[1] = u;
        return 0;
      },
      tight(GetParam()));
  double h = 0.3;
  double v = -1.0;
  integrator.reset(0.0, Eigen::Vector2d(h, v));
  double max_error = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double t_k = k * dt;
    const double t_next = (k + 1) * dt;
    u = 10.0 * std::sin(0.37 * k) - 2.0 * integrator.state()[0];
    integrator.reset(t_k, integrator.state());
    ASSERT_EQ(integrator.advance_to(t_next), AdvanceStatus::ReachedStopTime)
        << "tick " << k << ": " << integrator.message();
    ASSERT_EQ(integrator.time(), t_next);
    h += v * dt + 0.5 * u * dt * dt;
    v += u * dt;
    max_error = std::max(
        {max_error, std::abs(integrator.state()[0] - h), std::abs(integrator.state()[1] - v)});
  }
  EXPECT_LT(max_error, 1e-8);
  EXPECT_EQ(integrator.counters().restarts, 200);
}

// y'' + Kv y' + Kp y = 0 with Kp = 4, Kv = 5: poles l1 = -1, l2 = -4, so
// y = A e^{l1 t} + B e^{l2 t} with A = (v0 - l2 y0) / (l1 - l2), B = (l1 y0 - v0) / (l1 - l2).
// y' = 0 where e^{(l1 - l2) t} = -B l2 / (A l1), i.e. t* = ln(-B l2 / (A l1)) / (l1 - l2).
// From (y0, v0) = (1, -10): A = -2, B = 3, t* = ln(6) / 3, where y' rises through zero (the
// minimum of y); y itself crosses zero once, falling, at ln(1.5) / 3.
struct Overdamped {
  static constexpr double kp = 4.0;
  static constexpr double kv = 5.0;
  static constexpr double l1 = -1.0;
  static constexpr double l2 = -4.0;
  static constexpr double y0 = 1.0;
  static constexpr double v0 = -10.0;
  static constexpr double a = (v0 - l2 * y0) / (l1 - l2);
  static constexpr double b = (l1 * y0 - v0) / (l1 - l2);

  static RhsFunction rhs() {
    return [](double, ConstRef x, Ref xdot) {
      xdot[0] = x[1];
      xdot[1] = -kv * x[1] - kp * x[0];
      return 0;
    };
  }
  static double t_min() { return std::log(-b * l2 / (a * l1)) / (l1 - l2); }
  static double t_zero() { return std::log(-b / a) / (l1 - l2); }
  static double y(double t) { return a * std::exp(l1 * t) + b * std::exp(l2 * t); }
  static double yd(double t) { return a * l1 * std::exp(l1 * t) + b * l2 * std::exp(l2 * t); }
};

TEST_P(IntegratorMethodTest, EventFindsTimeOfMinimum) {
  ASSERT_NEAR(Overdamped::t_min(), std::log(6.0) / 3.0, 1e-15);
  Integrator integrator(2, Overdamped::rhs(), tight(GetParam()));
  integrator.set_event([](double, ConstRef x) { return x[1]; }, EventDirection::Rising);
  integrator.reset(0.0, Eigen::Vector2d(Overdamped::y0, Overdamped::v0));
  ASSERT_EQ(integrator.advance_to(2.0), AdvanceStatus::Event) << integrator.message();
  EXPECT_NEAR(integrator.time(), Overdamped::t_min(), 1e-8);
  EXPECT_NEAR(integrator.state()[0], Overdamped::y(Overdamped::t_min()), 1e-9);
  EXPECT_GT(integrator.counters().event_evals, 0);

  // Continuing passes the event and reaches the stop time with the right state.
  ASSERT_EQ(integrator.advance_to(2.0), AdvanceStatus::ReachedStopTime) << integrator.message();
  EXPECT_EQ(integrator.time(), 2.0);
  EXPECT_NEAR(integrator.state()[0], Overdamped::y(2.0), 1e-9);
  EXPECT_NEAR(integrator.state()[1], Overdamped::yd(2.0), 1e-9);
}

TEST_P(IntegratorMethodTest, EventDirectionFiltersCrossings) {
  Integrator integrator(2, Overdamped::rhs(), tight(GetParam()));
  // y only falls through zero: a Rising event on g = y never fires.
  integrator.set_event([](double, ConstRef x) { return x[0]; }, EventDirection::Rising);
  integrator.reset(0.0, Eigen::Vector2d(Overdamped::y0, Overdamped::v0));
  EXPECT_EQ(integrator.advance_to(2.0), AdvanceStatus::ReachedStopTime);

  integrator.set_event([](double, ConstRef x) { return x[0]; }, EventDirection::Falling);
  integrator.reset(0.0, Eigen::Vector2d(Overdamped::y0, Overdamped::v0));
  ASSERT_EQ(integrator.advance_to(2.0), AdvanceStatus::Event);
  EXPECT_NEAR(integrator.time(), Overdamped::t_zero(), 1e-8);

  // An event beyond the stop time is not reported, and the stop time is still exact.
  integrator.reset(0.0, Eigen::Vector2d(Overdamped::y0, Overdamped::v0));
  EXPECT_EQ(integrator.advance_to(0.1), AdvanceStatus::ReachedStopTime);
  EXPECT_EQ(integrator.time(), 0.1);

  integrator.clear_event();
  integrator.reset(0.0, Eigen::Vector2d(Overdamped::y0, Overdamped::v0));
  EXPECT_EQ(integrator.advance_to(2.0), AdvanceStatus::ReachedStopTime);
}

TEST_P(IntegratorMethodTest, EventStopTimeAfterEventMayLieBehindSolver) {
  // After an event the solver may stand past the next requested stop time; advance_to() must
  // still return exactly that time.
  Integrator integrator(2, Overdamped::rhs(), tight(GetParam()));
  integrator.set_event([](double, ConstRef x) { return x[1]; }, EventDirection::Any);
  integrator.reset(0.0, Eigen::Vector2d(Overdamped::y0, Overdamped::v0));
  ASSERT_EQ(integrator.advance_to(2.0), AdvanceStatus::Event);
  const double t_next = Overdamped::t_min() + 1e-6;
  ASSERT_EQ(integrator.advance_to(t_next), AdvanceStatus::ReachedStopTime) << integrator.message();
  EXPECT_EQ(integrator.time(), t_next);
  EXPECT_NEAR(integrator.state()[0], Overdamped::y(t_next), 1e-9);
  ASSERT_EQ(integrator.advance_to(2.0), AdvanceStatus::ReachedStopTime);
  EXPECT_NEAR(integrator.state()[0], Overdamped::y(2.0), 1e-9);
}

TEST_P(IntegratorMethodTest, CountersIncreaseAndAccumulateOverRestarts) {
  Integrator integrator(2, damped_oscillator(2.0, 0.1), IntegratorSettings{GetParam()});
  EXPECT_EQ(integrator.counters().steps, 0);
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  ASSERT_EQ(integrator.advance_to(1.0), AdvanceStatus::ReachedStopTime);
  const IntegratorCounters first = integrator.counters();
  EXPECT_GT(first.steps, 0);
  EXPECT_GE(first.rhs_evals, first.steps);
  EXPECT_EQ(first.restarts, 0);
  EXPECT_EQ(first.event_evals, 0);

  integrator.reset(1.0, integrator.state());
  EXPECT_EQ(integrator.counters().restarts, 1);
  EXPECT_EQ(integrator.counters().steps, first.steps);
  ASSERT_EQ(integrator.advance_to(2.0), AdvanceStatus::ReachedStopTime);
  const IntegratorCounters second = integrator.counters();
  EXPECT_GT(second.steps, first.steps);
  EXPECT_GT(second.rhs_evals, first.rhs_evals);
  EXPECT_GE(second.failed_steps, first.failed_steps);
  EXPECT_EQ(second.restarts, 1);
}

TEST_P(IntegratorMethodTest, NegativeRhsCodeGivesFailureWithMessage) {
  Integrator integrator(
      1,
      [](double t, ConstRef, Ref xdot) {
        xdot[0] = 1.0;
        return t > 0.5 ? -1 : 0;
      },
      IntegratorSettings{GetParam()});
  integrator.reset(0.0, Eigen::Matrix<double, 1, 1>(0.0));
  ASSERT_EQ(integrator.advance_to(0.25), AdvanceStatus::ReachedStopTime);
  ASSERT_EQ(integrator.advance_to(1.0), AdvanceStatus::Failure);
  EXPECT_NE(integrator.message().find(to_string(GetParam())), std::string::npos)
      << integrator.message();
  // The solver gives up promptly (CVODE Adams used to crawl towards t = 0.5 with ever smaller
  // steps until max_steps), and time() and state() stay at the last point returned.
  EXPECT_LT(integrator.counters().steps, 1000);
  EXPECT_EQ(integrator.time(), 0.25);
  EXPECT_NEAR(integrator.state()[0], 0.25, 1e-12);

  // A restart recovers, and a success clears the message.
  integrator.reset(0.0, Eigen::Matrix<double, 1, 1>(0.0));
  ASSERT_EQ(integrator.advance_to(0.25), AdvanceStatus::ReachedStopTime);
  EXPECT_TRUE(integrator.message().empty());
}

TEST_P(IntegratorMethodTest, PositiveRhsCodeIsRecoveredByCvode) {
  // One recoverable failure in the middle of the run: CVODE retries with a smaller step.
  // ERKStep and ARKStep (SUNDIALS 6.4) cannot recover from one there and fail instead (ARKStep
  // recovers only inside its Newton iteration).
  int calls = 0;
  Integrator integrator(
      2,
      [&calls](double, ConstRef x, Ref xdot) {
        xdot[0] = x[1];
        xdot[1] = -x[0];
        return ++calls == 20 ? 1 : 0;
      },
      tight(GetParam()));
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  if (GetParam() == IntegratorMethod::ArkodeErk || GetParam() == IntegratorMethod::ArkodeDirk) {
    EXPECT_EQ(integrator.advance_to(2.0), AdvanceStatus::Failure);
    EXPECT_NE(integrator.message().find("recoverable"), std::string::npos) << integrator.message();
    return;
  }
  ASSERT_EQ(integrator.advance_to(2.0), AdvanceStatus::ReachedStopTime) << integrator.message();
  EXPECT_NEAR(integrator.state()[0], std::cos(2.0), 1e-7);
}

TEST_P(IntegratorMethodTest, NonFiniteRhsGivesFailure) {
  Integrator integrator(
      1,
      [](double, ConstRef, Ref xdot) {
        xdot[0] = std::nan("");
        return 0;
      },
      IntegratorSettings{GetParam()});
  integrator.reset(0.0, Eigen::Matrix<double, 1, 1>(1.0));
  ASSERT_EQ(integrator.advance_to(1.0), AdvanceStatus::Failure);
  EXPECT_NE(integrator.message().find("non-finite"), std::string::npos) << integrator.message();
  EXPECT_EQ(integrator.state()[0], 1.0);
}

TEST_P(IntegratorMethodTest, ExceptionInRhsIsRethrownAfterTheSolverReturns) {
  Integrator integrator(
      1,
      [](double t, ConstRef, Ref xdot) -> int {
        if (t > 0.5) {
          throw std::runtime_error("plant exploded");
        }
        xdot[0] = 1.0;
        return 0;
      },
      IntegratorSettings{GetParam()});
  integrator.reset(0.0, Eigen::Matrix<double, 1, 1>(0.0));
  ASSERT_EQ(integrator.advance_to(0.25), AdvanceStatus::ReachedStopTime);
  EXPECT_THROW(integrator.advance_to(1.0), std::runtime_error);
  EXPECT_NE(integrator.message().find("plant exploded"), std::string::npos) << integrator.message();
  EXPECT_EQ(integrator.time(), 0.25);
  EXPECT_NEAR(integrator.state()[0], 0.25, 1e-12);
  integrator.reset(0.0, Eigen::Matrix<double, 1, 1>(0.0));
  EXPECT_EQ(integrator.advance_to(0.25), AdvanceStatus::ReachedStopTime);
}

TEST_P(IntegratorMethodTest, ExceptionInEventFunctionIsRethrown) {
  Integrator integrator(2, Overdamped::rhs(), IntegratorSettings{GetParam()});
  integrator.set_event([](double, ConstRef) -> double { throw std::logic_error("bad event"); });
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  EXPECT_THROW(integrator.advance_to(1.0), std::logic_error);
}

TEST_P(IntegratorMethodTest, TooManyStepsGivesFailure) {
  IntegratorSettings settings = tight(GetParam());
  settings.max_steps = 5;
  Integrator integrator(2, damped_oscillator(50.0, 0.0), settings);
  integrator.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  EXPECT_EQ(integrator.advance_to(10.0), AdvanceStatus::Failure);
  EXPECT_FALSE(integrator.message().empty());
}

// 150 independent damped oscillators with different frequencies: 300 states.
TEST_P(IntegratorMethodTest, ThreeHundredStatesMatchClosedForm) {
  constexpr Eigen::Index kOscillators = 150;
  VectorXd omega(kOscillators);
  for (Eigen::Index i = 0; i < kOscillators; ++i) {
    omega[i] = 0.5 + 0.02 * static_cast<double>(i);
  }
  const double zeta = 0.05;
  Integrator integrator(
      2 * kOscillators,
      [&omega, zeta](double, ConstRef x, Ref xdot) {
        for (Eigen::Index i = 0; i < kOscillators; ++i) {
          xdot[2 * i] = x[2 * i + 1];
          xdot[2 * i + 1] = -2.0 * zeta * omega[i] * x[2 * i + 1] - omega[i] * omega[i] * x[2 * i];
        }
        return 0;
      },
      tight(GetParam()));
  VectorXd x0(2 * kOscillators);
  for (Eigen::Index i = 0; i < kOscillators; ++i) {
    x0[2 * i] = 1.0;
    x0[2 * i + 1] = 0.0;
  }
  integrator.reset(0.0, x0);
  const double t = 3.0;
  ASSERT_EQ(integrator.advance_to(t), AdvanceStatus::ReachedStopTime) << integrator.message();
  for (Eigen::Index i = 0; i < kOscillators; ++i) {
    const Eigen::Vector2d expected = damped_oscillator_solution(omega[i], zeta, 1.0, 0.0, t);
    EXPECT_NEAR(integrator.state()[2 * i], expected[0], 1e-7) << "oscillator " << i;
    EXPECT_NEAR(integrator.state()[2 * i + 1], expected[1], 1e-7 * omega[i]) << "oscillator " << i;
  }
}

/// Runs `call`, expects InvalidInput and returns its parameter name.
template <class Call>
std::string invalid_parameter(Call call) {
  try {
    call();
  } catch (const InvalidInput& e) {
    return e.parameter();
  }
  return "(no InvalidInput thrown)";
}

RhsFunction zero_rhs() {
  return [](double, ConstRef, Ref xdot) {
    xdot.setZero();
    return 0;
  };
}

TEST(IntegratorSettingsTest, InvalidSettingsNameTheField) {
  const auto with = [](auto change) {
    IntegratorSettings s;
    change(s);
    return [s] { Integrator(2, zero_rhs(), s); };
  };
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(invalid_parameter(with([](auto& s) { s.rtol = 0.0; })), "integrator.rtol");
  EXPECT_EQ(invalid_parameter(with([](auto& s) { s.rtol = -1e-6; })), "integrator.rtol");
  EXPECT_EQ(invalid_parameter(with([nan](auto& s) { s.rtol = nan; })), "integrator.rtol");
  EXPECT_EQ(invalid_parameter(with([inf](auto& s) { s.atol = inf; })), "integrator.atol");
  EXPECT_EQ(invalid_parameter(with([](auto& s) { s.atol = 0.0; })), "integrator.atol");
  EXPECT_EQ(invalid_parameter(with([](auto& s) { s.max_steps = 0; })), "integrator.max_steps");
  EXPECT_EQ(invalid_parameter(with([](auto& s) { s.max_step = -1.0; })), "integrator.max_step");
  EXPECT_EQ(invalid_parameter(with([nan](auto& s) { s.max_step = nan; })), "integrator.max_step");
  EXPECT_EQ(invalid_parameter(with([](auto& s) { s.initial_step = -1e-3; })),
            "integrator.initial_step");
  EXPECT_EQ(invalid_parameter([] { Integrator(0, zero_rhs()); }), "integrator.dim");
  EXPECT_EQ(invalid_parameter([] { Integrator(2, RhsFunction{}); }), "integrator.rhs");
}

TEST(IntegratorSettingsTest, InvalidInitialStateAndStopTime) {
  Integrator integrator(2, zero_rhs());
  EXPECT_EQ(invalid_parameter([&] { integrator.reset(0.0, Eigen::Vector3d(1.0, 2.0, 3.0)); }),
            "integrator.x0");
  EXPECT_EQ(invalid_parameter([&] { integrator.reset(0.0, Eigen::Vector2d(1.0, std::nan(""))); }),
            "integrator.x0[1]");
  EXPECT_EQ(invalid_parameter([&] { integrator.reset(std::nan(""), Eigen::Vector2d(1.0, 2.0)); }),
            "integrator.t0");
  EXPECT_THROW(integrator.advance_to(1.0), std::logic_error);
  integrator.reset(1.0, Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(invalid_parameter([&] { integrator.advance_to(0.5); }), "integrator.t_stop");
  EXPECT_EQ(invalid_parameter([&] { integrator.advance_to(std::nan("")); }), "integrator.t_stop");
}

TEST(IntegratorSettingsTest, MethodNamesRoundTrip) {
  for (const IntegratorMethod method : kMethods) {
    EXPECT_EQ(parse_integrator_method(to_string(method)), method);
  }
  EXPECT_EQ(to_string(IntegratorMethod::CvodeAdams), "cvode-adams");
  EXPECT_EQ(to_string(IntegratorMethod::CvodeBdf), "cvode-bdf");
  EXPECT_EQ(to_string(IntegratorMethod::ArkodeErk), "arkode-erk");
  EXPECT_EQ(to_string(IntegratorMethod::ArkodeDirk), "arkode-dirk");
  EXPECT_EQ(invalid_parameter([] { parse_integrator_method("CVODE-BDF", "plant.integrator"); }),
            "plant.integrator");
  EXPECT_EQ(invalid_parameter([] { parse_integrator_method("rk4"); }), "integrator");
}

TEST(IntegratorMoveTest, MovedIntegratorKeepsWorking) {
  Integrator first(2, damped_oscillator(1.0, 0.0));
  first.reset(0.0, Eigen::Vector2d(1.0, 0.0));
  ASSERT_EQ(first.advance_to(0.5), AdvanceStatus::ReachedStopTime);
  Integrator second = std::move(first);
  ASSERT_EQ(second.advance_to(1.0), AdvanceStatus::ReachedStopTime);
  EXPECT_NEAR(second.state()[0], std::cos(1.0), 1e-6);
}

// SUNDIALS is linked statically into libodilab_core.so with its symbols hidden, so that
// Simbody's bundled old SUNDIALS cannot clash with it (TOOLCHAIN.md, crash 2).
TEST(IntegratorLinkageTest, CoreLibraryExportsNoSundialsSymbol) {
  const std::string library = ODILAB_BINARY_DIR "/lib/libodilab_core.so";
  if (std::system("nm --version > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "nm is not available";
  }
  ASSERT_TRUE(std::filesystem::exists(library)) << library;
  const auto lines = test::command_lines("nm -D " + library);
  ASSERT_TRUE(lines.has_value());
  std::vector<std::string> offending;
  long symbols = 0;
  for (const std::string& text : *lines) {
    const std::string name = text.substr(text.find_last_of(' ') + 1);
    ++symbols;
    for (const char* prefix : {"N_V", "CVode", "ARKStep", "ERKStep", "SUN"}) {
      if (name.starts_with(prefix)) {
        offending.push_back(name);
      }
    }
  }
  EXPECT_GT(symbols, 0);
  EXPECT_TRUE(offending.empty()) << offending.size() << " SUNDIALS symbols exported, first "
                                 << offending.front();
}

}  // namespace
}  // namespace odilab::core
