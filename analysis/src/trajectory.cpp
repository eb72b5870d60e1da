#include "odilab/analysis/trajectory.hpp"

#include "odilab/analysis/saturated_ode.hpp"
#include "odilab/core/error.hpp"

#include <cmath>
#include <limits>

namespace odilab::analysis {
namespace {

constexpr long kMaxSamples = 100'000'000;

core::IntegratorCounters operator-(const core::IntegratorCounters& after,
                                   const core::IntegratorCounters& before) {
  return {after.steps - before.steps, after.rhs_evals - before.rhs_evals,
          after.event_evals - before.event_evals, after.failed_steps - before.failed_steps,
          after.restarts - before.restarts};
}

void require_initial_state(double h0, double hd0, double t_end) {
  core::require_finite("h0", h0);
  core::require_finite("hd0", hd0);
  core::require_positive("t_end", t_end);
}

}  // namespace

long sample_count(double t_end, double dt) {
  core::require_in_range("t_end", t_end, 0.0, std::numeric_limits<double>::max());
  core::require_positive("dt", dt);
  const double last = std::floor(t_end / dt * (1.0 + 1e-9));
  if (!(last < static_cast<double>(kMaxSamples))) {
    throw core::InvalidInput("samples", core::format_number(last + 1.0),
                             "at most 1e8 samples (t_end / dt < 1e8)");
  }
  return static_cast<long>(last) + 1;
}

std::vector<TrajectorySample> closed_form_trajectory(const Gains& gains, double h0, double hd0,
                                                     double t_end, double dt) {
  const SaturatedOde ode(gains, h0, hd0);
  const long n = sample_count(t_end, dt);
  std::vector<TrajectorySample> samples;
  samples.reserve(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const OdeState x = ode.state(t);
    samples.push_back({t, x.y, x.yd, x.ydd});
  }
  return samples;
}

const char* to_string(MinimumLocation location) {
  switch (location) {
    case MinimumLocation::Start:
      return "start";
    case MinimumLocation::Interior:
      return "interior";
    case MinimumLocation::End:
      return "end";
  }
  return "unknown";
}

struct TrajectoryIntegrator::Impl {
  Impl(const NonlinearGains& g, const core::IntegratorSettings& settings)
      : gains(g),
        integrator(
            2,
            [this](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                   Eigen::Ref<Eigen::VectorXd> xdot) {
              xdot[0] = x[1];
              xdot[1] = hdd(x[0], x[1]);
              return 0;
            },
            settings) {}

  // h'' = -Kv_eq(h) h' - Kp_eq(h) h (eqs. 28-29 in the saturated ODE).
  double hdd(double h, double hd) const { return -gains.kv_eq(h) * hd - gains.kp_eq(h) * h; }

  void use_event(bool on) {
    if (on == event_installed) {
      return;
    }
    if (on) {
      // A rising zero of h' is a local minimum of h.
      integrator.set_event([](double, const Eigen::Ref<const Eigen::VectorXd>& x) { return x[1]; },
                           core::EventDirection::Rising);
    } else {
      integrator.clear_event();
    }
    event_installed = on;
  }

  NonlinearGains gains;
  core::Integrator integrator;
  bool event_installed = false;
};

TrajectoryIntegrator::TrajectoryIntegrator(const NonlinearGains& gains,
                                           const core::IntegratorSettings& settings) {
  require_valid(gains);
  impl_ = std::make_unique<Impl>(gains, settings);
}

TrajectoryIntegrator::~TrajectoryIntegrator() = default;
TrajectoryIntegrator::TrajectoryIntegrator(TrajectoryIntegrator&&) noexcept = default;
TrajectoryIntegrator& TrajectoryIntegrator::operator=(TrajectoryIntegrator&&) noexcept = default;

void TrajectoryIntegrator::set_gains(const NonlinearGains& gains) {
  require_valid(gains);
  impl_->gains = gains;
}

const NonlinearGains& TrajectoryIntegrator::gains() const {
  return impl_->gains;
}

const core::IntegratorCounters& TrajectoryIntegrator::counters() const {
  return impl_->integrator.counters();
}

NumericalMinimum TrajectoryIntegrator::minimum(double h0, double hd0, double t_end) {
  require_initial_state(h0, hd0, t_end);
  core::Integrator& integrator = impl_->integrator;
  const core::IntegratorCounters before = integrator.counters();
  impl_->use_event(true);
  integrator.reset(0.0, Eigen::Vector2d(h0, hd0));

  NumericalMinimum result;
  result.t_s = 0.0;
  result.value_m = h0;
  result.location = MinimumLocation::Start;
  core::AdvanceStatus status = core::AdvanceStatus::Event;
  while (status == core::AdvanceStatus::Event && integrator.time() < t_end) {
    status = integrator.advance_to(t_end);
    if (status == core::AdvanceStatus::Event && integrator.state()[0] < result.value_m) {
      result.t_s = integrator.time();
      result.value_m = integrator.state()[0];
      result.location = MinimumLocation::Interior;
    }
  }
  result.completed = status != core::AdvanceStatus::Failure;
  if (!result.completed) {
    result.message = integrator.message();
  }
  result.h_end_m = integrator.state()[0];
  result.hd_end_mps = integrator.state()[1];
  if (result.completed && result.h_end_m < result.value_m) {
    result.t_s = integrator.time();
    result.value_m = result.h_end_m;
    result.location = MinimumLocation::End;
  }
  result.viable = result.value_m >= 0.0;
  result.counters = integrator.counters() - before;
  return result;
}

SampledTrajectory TrajectoryIntegrator::sample(double h0, double hd0, double t_end, double dt) {
  require_initial_state(h0, hd0, t_end);
  const long n = sample_count(t_end, dt);
  core::Integrator& integrator = impl_->integrator;
  const core::IntegratorCounters before = integrator.counters();
  impl_->use_event(false);
  integrator.reset(0.0, Eigen::Vector2d(h0, hd0));

  SampledTrajectory result;
  result.samples.reserve(static_cast<std::size_t>(n));
  result.samples.push_back({0.0, h0, hd0, impl_->hdd(h0, hd0)});
  result.completed = true;
  for (long k = 1; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (integrator.advance_to(t) == core::AdvanceStatus::Failure) {
      result.completed = false;
      result.message = integrator.message();
      break;
    }
    const double h = integrator.state()[0];
    const double hd = integrator.state()[1];
    result.samples.push_back({t, h, hd, impl_->hdd(h, hd)});
  }
  result.counters = integrator.counters() - before;
  return result;
}

NumericalMinimum numerical_minimum(const NonlinearGains& gains, double h0, double hd0, double t_end,
                                   const core::IntegratorSettings& settings) {
  return TrajectoryIntegrator(gains, settings).minimum(h0, hd0, t_end);
}

}  // namespace odilab::analysis
