#include "constructed_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include <Eigen/QR>

namespace odilab::controller::qp::testing {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::MatrixXd random_matrix(std::mt19937_64& rng, int rows, int cols) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) {
      m(i, j) = normal(rng);
    }
  }
  return m;
}

// H = Q diag(lambda) Q' with lambda log-spaced in [1/condition, 1] (times a random scale).
Eigen::MatrixXd random_hessian(std::mt19937_64& rng, int n, double condition) {
  const Eigen::MatrixXd Q =
      Eigen::HouseholderQR<Eigen::MatrixXd>(random_matrix(rng, n, n)).householderQ();
  Eigen::VectorXd lambda(n);
  for (int i = 0; i < n; ++i) {
    const double t = n > 1 ? static_cast<double>(i) / (n - 1) : 0.0;
    lambda(i) = std::pow(condition, -t);
  }
  Eigen::MatrixXd H = Q * lambda.asDiagonal() * Q.transpose();
  return 0.5 * (H + H.transpose());
}

}  // namespace

ConstructedQp construct_qp(const ConstructionOptions& o, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int n = o.n;
  const int n_rows = o.n_rows + o.duplicated_rows;
  ConstructedQp c;
  Problem& p = c.problem;
  p = Problem::zeros(n, o.n_eq, n_rows);
  p.H = random_hessian(rng, n, o.condition);
  p.A_eq = random_matrix(rng, o.n_eq, n);
  p.C.topRows(o.n_rows) = random_matrix(rng, o.n_rows, n);
  c.x = random_matrix(rng, n, 1);
  c.y_eq = random_matrix(rng, o.n_eq, 1);
  c.z_row.setZero(n_rows);
  c.z_bound.setZero(n);
  p.b_eq = p.A_eq * c.x;

  // Pick the active sides among rows and bounds, at most n - n_eq of them.
  const int room = n - o.n_eq;
  const int n_active = std::min(room, static_cast<int>(std::lround(o.active_fraction * room)));
  std::vector<int> candidates(o.n_rows + n);
  std::iota(candidates.begin(), candidates.end(), 0);
  std::shuffle(candidates.begin(), candidates.end(), rng);
  std::vector<bool> active(o.n_rows + n, false);
  for (int k = 0; k < n_active; ++k) {
    active[candidates[k]] = true;
  }
  const auto multiplier = [&]() {
    return uniform(rng) < o.weak_fraction ? 0.0 : 0.1 + 2.0 * uniform(rng);
  };
  const auto slack = [&]() { return 0.1 + uniform(rng); };
  const Eigen::VectorXd s = p.C.topRows(o.n_rows) * c.x;
  for (int i = 0; i < o.n_rows; ++i) {
    const double other = uniform(rng) < 0.3 ? kInf : slack();
    if (active[i]) {
      const bool lower = uniform(rng) < 0.5;
      const double z = multiplier();
      c.z_row(i) = lower ? -z : z;
      p.l(i) = lower ? s(i) : s(i) - other;
      p.u(i) = lower ? s(i) + other : s(i);
    } else {
      p.l(i) = uniform(rng) < 0.2 ? -kInf : s(i) - slack();
      p.u(i) = s(i) + other;
    }
  }
  for (int i = 0; i < n; ++i) {
    const bool bounded = active[o.n_rows + i] || uniform(rng) < 0.5;
    if (!bounded) {
      continue;
    }
    if (active[o.n_rows + i]) {
      const bool lower = uniform(rng) < 0.5;
      const double z = multiplier();
      c.z_bound(i) = lower ? -z : z;
      p.lb(i) = lower ? c.x(i) : c.x(i) - slack();
      p.ub(i) = lower ? c.x(i) + slack() : c.x(i);
    } else {
      p.lb(i) = c.x(i) - slack();
      p.ub(i) = c.x(i) + slack();
    }
  }
  // Duplicates of active rows (same sides): degenerate, multipliers no longer unique.
  int copies = 0;
  for (int i = 0; i < o.n_rows && copies < o.duplicated_rows; ++i) {
    if (active[i]) {
      const int k = o.n_rows + copies++;
      p.C.row(k) = p.C.row(i);
      p.l(k) = p.l(i);
      p.u(k) = p.u(i);
    }
  }
  for (; copies < o.duplicated_rows; ++copies) {
    p.C.row(o.n_rows + copies).setZero();
  }
  c.unique_multipliers = o.duplicated_rows == 0;
  p.g = -(p.H * c.x + p.A_eq.transpose() * c.y_eq + p.C.transpose() * c.z_row + c.z_bound);
  return c;
}

void drift(Problem& p, std::mt19937_64& rng, std::normal_distribution<double>& normal,
           double g_sigma, double side_sigma) {
  for (Eigen::Index i = 0; i < p.g.size(); ++i) {
    p.g(i) += g_sigma * normal(rng);
  }
  for (Eigen::Index i = 0; i < p.l.size(); ++i) {
    const double shift = side_sigma * normal(rng);
    p.l(i) += shift;
    p.u(i) += shift;
  }
}

}  // namespace odilab::controller::qp::testing
