#include <algorithm>
#include <cmath>
#include <limits>

#include "odilab/controller/qp/kkt.hpp"
#include "odilab/controller/qp/result.hpp"

namespace odilab::controller::qp {
namespace {

double scaled_violation(double value, double lower, double upper) {
  const double below = lower - value;
  const double above = value - upper;
  if (below > 0.0) {
    return below / std::max(1.0, std::abs(lower));
  }
  if (above > 0.0) {
    return above / std::max(1.0, std::abs(upper));
  }
  return 0.0;
}

double sign_error(Side side, double z) {
  switch (side) {
    case Side::Inactive:
      return std::abs(z);
    case Side::Lower:
      return std::max(0.0, z);
    case Side::Upper:
      return std::max(0.0, -z);
  }
  return std::abs(z);
}

// |z| |value - side| / max(1, |side|) for the active side (selected by the sign of z when
// the active set names none).
double complementarity_error(Side active, double z, double value, double lower, double upper) {
  if (z == 0.0) {
    return 0.0;
  }
  const bool use_lower = active == Side::Lower || (active == Side::Inactive && z < 0.0);
  const double side = use_lower ? lower : upper;
  if (!std::isfinite(side)) {
    return std::abs(z) * std::numeric_limits<double>::infinity();
  }
  return std::abs(z) * std::abs(value - side) / std::max(1.0, std::abs(side));
}

Side side_of(const std::vector<Side>& sides, Eigen::Index i) {
  return i < static_cast<Eigen::Index>(sides.size()) ? sides[i] : Side::Inactive;
}

}  // namespace

double KktResiduals::max() const {
  return std::max({stationarity, primal, dual_sign, complementarity});
}

KktResiduals kkt_residuals(const Problem& p, const Result& result, Eigen::VectorXd& work) {
  const Eigen::Index n = p.g.size();
  const Eigen::Index n_eq = p.b_eq.size();
  const Eigen::Index n_rows = p.l.size();
  const Eigen::VectorXd& x = result.x;
  work.resize(kkt_work_size(p));
  auto r = work.head(n);
  auto term = work.segment(n, n);
  auto Ax = work.segment(2 * n, n_eq);
  auto Cx = work.tail(n_rows);
  double scale = std::max(1.0, p.g.lpNorm<Eigen::Infinity>());
  term.noalias() = p.H * x;
  scale = std::max(scale, term.lpNorm<Eigen::Infinity>());
  r = term + p.g;
  if (p.b_eq.size() > 0) {
    term.noalias() = p.A_eq.transpose() * result.y_eq;
    scale = std::max(scale, term.lpNorm<Eigen::Infinity>());
    r += term;
  }
  if (p.l.size() > 0) {
    term.noalias() = p.C.transpose() * result.z_row;
    scale = std::max(scale, term.lpNorm<Eigen::Infinity>());
    r += term;
  }
  scale = std::max(scale, result.z_bound.lpNorm<Eigen::Infinity>());
  r += result.z_bound;

  KktResiduals kkt;
  kkt.stationarity = r.lpNorm<Eigen::Infinity>() / scale;
  const double multiplier_scale =
      std::max({1.0, result.y_eq.lpNorm<Eigen::Infinity>(), result.z_row.lpNorm<Eigen::Infinity>(),
                result.z_bound.lpNorm<Eigen::Infinity>()});
  if (n_eq > 0) {
    Ax.noalias() = p.A_eq * x;
  }
  if (n_rows > 0) {
    Cx.noalias() = p.C * x;
  }
  for (Eigen::Index i = 0; i < n_eq; ++i) {
    const double value = Ax(i);
    kkt.primal = std::max(kkt.primal, scaled_violation(value, p.b_eq(i), p.b_eq(i)));
  }
  for (Eigen::Index i = 0; i < n_rows; ++i) {
    const double value = Cx(i);
    const double z = result.z_row(i);
    kkt.primal = std::max(kkt.primal, scaled_violation(value, p.l(i), p.u(i)));
    const Side side = side_of(result.active.rows, i);
    kkt.dual_sign = std::max(kkt.dual_sign, sign_error(side, z));
    kkt.complementarity =
        std::max(kkt.complementarity, complementarity_error(side, z, value, p.l(i), p.u(i)));
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const double z = result.z_bound(i);
    kkt.primal = std::max(kkt.primal, scaled_violation(x(i), p.lb(i), p.ub(i)));
    const Side side = side_of(result.active.bounds, i);
    kkt.dual_sign = std::max(kkt.dual_sign, sign_error(side, z));
    kkt.complementarity =
        std::max(kkt.complementarity, complementarity_error(side, z, x(i), p.lb(i), p.ub(i)));
  }
  kkt.dual_sign /= multiplier_scale;
  kkt.complementarity /= multiplier_scale;
  return kkt;
}

Eigen::Index kkt_work_size(const Problem& problem) {
  return 2 * problem.g.size() + problem.b_eq.size() + problem.l.size();
}

KktResiduals kkt_residuals(const Problem& problem, const Result& result) {
  Eigen::VectorXd work(kkt_work_size(problem));
  return kkt_residuals(problem, result, work);
}

}  // namespace odilab::controller::qp
