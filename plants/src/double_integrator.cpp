#include "odilab/plants/double_integrator.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "odilab/core/error.hpp"

namespace odilab::plants {

std::string_view to_string(Stepping stepping) {
  switch (stepping) {
    case Stepping::Exact:
      return "exact";
    case Stepping::CvodeAdams:
      return "cvode-adams";
    case Stepping::CvodeBdf:
      return "cvode-bdf";
    case Stepping::ArkodeErk:
      return "arkode-erk";
  }
  return "exact";
}

Stepping parse_stepping(std::string_view text, const std::string& parameter) {
  for (Stepping s :
       {Stepping::Exact, Stepping::CvodeAdams, Stepping::CvodeBdf, Stepping::ArkodeErk}) {
    if (text == to_string(s)) {
      return s;
    }
  }
  throw core::InvalidInput(parameter, std::string(text),
                           "exact, cvode-adams, cvode-bdf or arkode-erk");
}

namespace {

core::IntegratorMethod method_of(Stepping stepping) {
  switch (stepping) {
    case Stepping::CvodeBdf:
      return core::IntegratorMethod::CvodeBdf;
    case Stepping::ArkodeErk:
      return core::IntegratorMethod::ArkodeErk;
    case Stepping::Exact:
    case Stepping::CvodeAdams:
      break;
  }
  return core::IntegratorMethod::CvodeAdams;
}

}  // namespace

/// The SUNDIALS side: the held input lives here, at a stable address captured by the
/// right-hand side, so that DoubleIntegrator stays movable.
struct DoubleIntegrator::Sundials {
  double u = 0;
  core::Integrator integrator;
  Eigen::Vector2d x0 = Eigen::Vector2d::Zero();

  explicit Sundials(const core::IntegratorSettings& settings)
      : integrator(
            2,
            [this](double, const Eigen::Ref<const Eigen::VectorXd>& x,
                   Eigen::Ref<Eigen::VectorXd> xdot) {
              xdot[0] = x[1];
              xdot[1] = u;
              return 0;
            },
            settings) {}
  ~Sundials() = default;
  Sundials(const Sundials&) = delete;
  Sundials& operator=(const Sundials&) = delete;
};

DoubleIntegrator::DoubleIntegrator(Stepping stepping, const core::IntegratorSettings& settings)
    : stepping_(stepping) {
  if (stepping != Stepping::Exact) {
    core::IntegratorSettings s = settings;
    s.method = method_of(stepping);
    sundials_ = std::make_unique<Sundials>(s);
  }
}

DoubleIntegrator::~DoubleIntegrator() = default;
DoubleIntegrator::DoubleIntegrator(DoubleIntegrator&&) noexcept = default;
DoubleIntegrator& DoubleIntegrator::operator=(DoubleIntegrator&&) noexcept = default;

void DoubleIntegrator::reset(double t0_s, const DoubleIntegratorState& state) {
  core::require_finite("t0", t0_s);
  core::require_finite("x0", state.x_m);
  core::require_finite("xd0", state.xd_mps);
  t_s_ = t0_s;
  state_ = state;
}

bool DoubleIntegrator::step_to(double t_next_s, double u_mps2) {
  if (!(t_next_s >= t_s_) || !std::isfinite(t_next_s) || !std::isfinite(u_mps2)) {
    throw std::invalid_argument(
        "odilab::plants::DoubleIntegrator::step_to: needs a finite t_next >= time() and a "
        "finite u");
  }
  if (!sundials_) {
    state_ = zoh_step(state_, u_mps2, t_next_s - t_s_);
    t_s_ = t_next_s;
    return true;
  }
  Sundials& s = *sundials_;
  s.u = u_mps2;
  s.x0[0] = state_.x_m;
  s.x0[1] = state_.xd_mps;
  s.integrator.reset(t_s_, s.x0);
  const core::AdvanceStatus status = s.integrator.advance_to(t_next_s);
  const Eigen::VectorXd& x = s.integrator.state();
  state_ = {x[0], x[1]};
  t_s_ = s.integrator.time();
  return status == core::AdvanceStatus::ReachedStopTime;
}

core::IntegratorCounters DoubleIntegrator::counters() const {
  return sundials_ ? sundials_->integrator.counters() : core::IntegratorCounters{};
}

const std::string& DoubleIntegrator::message() const {
  static const std::string kEmpty;
  return sundials_ ? sundials_->integrator.message() : kEmpty;
}

}  // namespace odilab::plants
