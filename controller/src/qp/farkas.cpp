#include "odilab/controller/qp/farkas.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "odilab/controller/qp/solver.hpp"

namespace odilab::controller::qp {
namespace {

/// One finite side of a constraint: which constraint, its unit normal's scale, its side value
/// and sign (+1 lower side / equality, -1 upper side).
struct FiniteSide {
  enum Kind { kEquality, kRow, kBound } kind;
  int index;
  double scale;  // 1 / |normal| (1 for a zero normal)
  double value;  // the side, times scale
  double sign;
};

double inverse_norm(const Eigen::Ref<const Eigen::RowVectorXd>& row) {
  const double n = row.norm();
  return n > 0 ? 1.0 / n : 1.0;
}

}  // namespace

std::optional<FarkasCertificate> farkas_certificate(const Problem& p, double tolerance,
                                                    const Settings& settings) {
  const int n = p.num_variables();
  std::vector<FiniteSide> sides;
  for (int i = 0; i < p.num_equalities(); ++i) {
    const double s = inverse_norm(p.A_eq.row(i));
    sides.push_back({FiniteSide::kEquality, i, s, s * p.b_eq[i], 1.0});
  }
  for (int i = 0; i < p.num_rows(); ++i) {
    const double s = inverse_norm(p.C.row(i));
    if (std::isfinite(p.l[i])) {
      sides.push_back({FiniteSide::kRow, i, s, s * p.l[i], 1.0});
    }
    if (std::isfinite(p.u[i])) {
      sides.push_back({FiniteSide::kRow, i, s, -s * p.u[i], -1.0});
    }
  }
  for (int j = 0; j < n; ++j) {
    if (std::isfinite(p.lb[j])) {
      sides.push_back({FiniteSide::kBound, j, 1.0, p.lb[j], 1.0});
    }
    if (std::isfinite(p.ub[j])) {
      sides.push_back({FiniteSide::kBound, j, 1.0, -p.ub[j], -1.0});
    }
  }
  const int m = static_cast<int>(sides.size());
  // K: column k the scaled normal of side k with its sign, so that K w = 0 is stationarity.
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, m);
  for (int k = 0; k < m; ++k) {
    const FiniteSide& s = sides[static_cast<std::size_t>(k)];
    if (s.kind == FiniteSide::kEquality) {
      K.col(k) = s.scale * p.A_eq.row(s.index).transpose();
    } else if (s.kind == FiniteSide::kRow) {
      K.col(k) = s.sign * s.scale * p.C.row(s.index).transpose();
    } else {
      K(s.index, k) = s.sign;
    }
  }
  Problem q = Problem::zeros(m, 1, 0);
  q.H = K.transpose() * K;
  for (int k = 0; k < m; ++k) {
    const FiniteSide& s = sides[static_cast<std::size_t>(k)];
    q.A_eq(0, k) = s.value;
    if (s.kind != FiniteSide::kEquality) {
      q.lb[k] = 0.0;
    }
  }
  q.b_eq[0] = 1.0;
  Solver solver(settings);
  const Result& r = solver.solve(q);
  if (r.status != Status::Optimal) {
    return std::nullopt;  // no w with sides' w = 1: not even the gap can be positive
  }
  const Eigen::VectorXd& w = r.x;
  FarkasCertificate c;
  c.stationarity = (K * w).lpNorm<Eigen::Infinity>();
  if (!(c.stationarity <= tolerance)) {
    return std::nullopt;
  }
  c.y_eq = Eigen::VectorXd::Zero(p.num_equalities());
  c.z_lower = c.z_upper = Eigen::VectorXd::Zero(p.num_rows());
  c.w_lower = c.w_upper = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < m; ++k) {
    const FiniteSide& s = sides[static_cast<std::size_t>(k)];
    // The solver meets w >= 0 to its primal tolerance; the multipliers are exactly >= 0.
    const double z = s.scale * (s.kind == FiniteSide::kEquality ? w[k] : std::max(0.0, w[k]));
    if (s.kind == FiniteSide::kEquality) {
      c.y_eq[s.index] = z;
    } else if (s.kind == FiniteSide::kRow) {
      (s.sign > 0 ? c.z_lower : c.z_upper)[s.index] = z;
    } else {
      (s.sign > 0 ? c.w_lower : c.w_upper)[s.index] = z;
    }
  }
  return c;
}

double FarkasCertificate::largest() const {
  double m = 0;
  for (const Eigen::VectorXd* v : {&y_eq, &z_lower, &z_upper, &w_lower, &w_upper}) {
    if (v->size() > 0) {
      m = std::max(m, v->cwiseAbs().maxCoeff());
    }
  }
  return m;
}

bool FarkasCertificate::row_in_conflict(int i, double threshold) const {
  return std::max(z_lower[i], z_upper[i]) > threshold * largest();
}

bool FarkasCertificate::bound_in_conflict(int j, double threshold) const {
  return std::max(w_lower[j], w_upper[j]) > threshold * largest();
}

bool FarkasCertificate::equality_in_conflict(int i, double threshold) const {
  return std::abs(y_eq[i]) > threshold * largest();
}

}  // namespace odilab::controller::qp
