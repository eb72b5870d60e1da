#include "odilab/analysis/saturated_ode.hpp"

#include "odilab/core/error.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace odilab::analysis {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Discriminant Kv^2/4 - Kp with one rounding (fma), snapped to 0 within the critical tolerance.
double discriminant(const Gains& gains) {
  const double a = 0.5 * gains.kv;
  const double d = std::fma(a, a, -gains.kp);
  return std::abs(d) <= kCriticalTolerance * gains.kp ? 0.0 : d;
}

DampingRegime regime_of(double discriminant) {
  if (discriminant > 0.0) {
    return DampingRegime::Overdamped;
  }
  return discriminant == 0.0 ? DampingRegime::Critical : DampingRegime::Underdamped;
}

// (1 - exp(-x)) / x for x >= 0, continuous at 0.
double one_minus_exp_over(double x) {
  return x == 0.0 ? 1.0 : -std::expm1(-x) / x;
}

}  // namespace

const char* to_string(DampingRegime regime) {
  switch (regime) {
    case DampingRegime::Overdamped:
      return "overdamped";
    case DampingRegime::Critical:
      return "critical";
    case DampingRegime::Underdamped:
      return "underdamped";
  }
  return "unknown";
}

DampingRegime damping_regime(const Gains& gains) {
  require_valid(gains);
  return regime_of(discriminant(gains));
}

Poles poles(const Gains& gains) {
  require_valid(gains);
  const double a = 0.5 * gains.kv;
  const double d = discriminant(gains);
  const DampingRegime regime = regime_of(d);
  if (d < 0.0) {
    const double w = std::sqrt(-d);
    return {{-a, w}, {-a, -w}, regime};  // eq. 26, xi < 1
  }
  const double s = std::sqrt(d);
  // eq. 26: lambda_{1,2} = -Kv/2 (1 -/+ sqrt(1 - xi^-2)) = -a -/+ ... ; lambda_1 written as
  // -Kp / (a + s) (lambda_1 lambda_2 = Kp) to avoid cancellation when xi >> 1.
  return {{-gains.kp / (a + s), 0.0}, {-(a + s), 0.0}, regime};
}

SaturatedOde::SaturatedOde(const Gains& gains, double h0, double hd0)
    : gains_(gains), h0_(h0), hd0_(hd0) {
  require_valid(gains);
  core::require_finite("h0", h0);
  core::require_finite("hd0", hd0);
  const double d = discriminant(gains);
  regime_ = regime_of(d);
  a_ = 0.5 * gains.kv;
  root_ = std::sqrt(std::abs(d));
  lambda_1_ = d >= 0.0 ? -gains.kp / (a_ + root_) : -a_;
  b_ = hd0 + a_ * h0;
  p_ = gains.kp * h0 + a_ * hd0;
}

OdeState SaturatedOde::state(double t) const {
  core::require_in_range("t", t, 0.0, kInf);
  double c = 0.0;  // exp(-a t) cosh(s t)   or exp(-a t) cos(w t)
  double s = 0.0;  // exp(-a t) sinh(s t)/s or exp(-a t) sin(w t)/w  (-> t exp(-a t) at s = 0)
  double d = 0.0;  // s^2 (signed)
  if (regime_ == DampingRegime::Underdamped) {
    const double e = std::exp(-a_ * t);
    c = e * std::cos(root_ * t);
    s = e * std::sin(root_ * t) / root_;
    d = -root_ * root_;
  } else {
    // exp(-a t) cosh(s t) = exp(lambda_1 t) (1 + exp(-2 s t)) / 2 and
    // exp(-a t) sinh(s t) / s = exp(lambda_1 t) t (1 - exp(-2 s t)) / (2 s t): no overflow for
    // large t, no cancellation as s -> 0.
    const double e = std::exp(lambda_1_ * t);
    const double x = 2.0 * root_ * t;
    c = 0.5 * e * (1.0 + std::exp(-x));
    s = e * t * one_minus_exp_over(x);
    d = root_ * root_;
  }
  // y = h0 C + (hd0 + a h0) S; y' = hd0 C - (Kp h0 + a hd0) S, using C' = -a C + d S and
  // S' = C - a S; y'' = -(a hd0 + P) C + (d hd0 + a P) S.
  const double y = h0_ * c + b_ * s;
  const double yd = hd0_ * c - p_ * s;
  const double ydd = -(a_ * hd0_ + p_) * c + (d * hd0_ + a_ * p_) * s;
  return {y, yd, ydd};
}

Minimum SaturatedOde::minimum() const {
  Minimum best{0.0, h0_, MinimumKind::AtStart};
  if (regime_ == DampingRegime::Underdamped) {
    // y' = exp(-a t) (alpha cos wt + beta sin wt) = exp(-a t) R cos(wt - theta); local minima at
    // wt = theta - pi/2 + 2 k pi, and successive minima shrink by exp(-2 pi a / w): the first
    // one (t >= 0) is the lowest.
    const double alpha = hd0_;
    const double beta = -p_ / root_;
    if (alpha == 0.0 && beta == 0.0) {
      return best;  // y == 0
    }
    double phase = std::atan2(beta, alpha) - 0.5 * std::numbers::pi;
    if (phase < 0.0) {
      phase += 2.0 * std::numbers::pi;
    }
    const double t1 = phase / root_;
    const double y1 = state(t1).y;
    if (y1 < best.value_m) {
      best = {t1, y1, MinimumKind::Interior};
    }
    return best;
  }
  // Real poles: y' = 0 iff tanh(s t)/s = hd0 / P, at most one t > 0; it exists iff hd0 and P
  // have the same sign and s |hd0| < |P|.
  if (hd0_ * p_ > 0.0 && root_ * std::abs(hd0_) < std::abs(p_)) {
    const double r = hd0_ / p_;
    const double t_star = root_ > 0.0 ? std::atanh(root_ * r) / root_ : r;
    // On the viability boundary (hd0 = lambda_2 h0, e.g. the activation state under its own
    // eq. 27 gains) s r rounds to 1 and t* = inf: the stationary point is never reached and
    // the asymptote below applies.
    if (std::isfinite(t_star)) {
      const double y_star = state(t_star).y;
      if (y_star < best.value_m) {
        best = {t_star, y_star, MinimumKind::Interior};
      }
    }
  }
  if (0.0 < best.value_m) {
    best = {kInf, 0.0, MinimumKind::Asymptotic};  // y -> 0 as t -> inf, never reached
  }
  return best;
}

bool SaturatedOde::viable() const {
  return ViabilityClassifier(gains_)(h0_, hd0_);
}

ViabilityClassifier::ViabilityClassifier(const Gains& gains) {
  const Poles p = poles(gains);
  real_poles_ = p.regime != DampingRegime::Underdamped;
  lambda_2_ = real_poles_ ? p.lambda_2.real() : std::numeric_limits<double>::quiet_NaN();
}

bool is_viable(const Gains& gains, double h0, double hd0) {
  core::require_finite("h0", h0);
  core::require_finite("hd0", hd0);
  return ViabilityClassifier(gains)(h0, hd0);
}

}  // namespace odilab::analysis
