#include "workspace.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "problem_check.hpp"

namespace odilab::controller::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool exceeds(double violation, double side, double tolerance) {
  return violation > tolerance * std::max(1.0, std::abs(side));
}

// True when a and b (of one size) hold the same bits, so everything derived from a still
// holds for b.
bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  // (memcmp must not see the null data pointer of an empty matrix.)
  return a.size() == 0 ||
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

Side side_of(Kind kind) {
  return (kind == Kind::RowLower || kind == Kind::BoundLower) ? Side::Lower : Side::Upper;
}

}  // namespace

void Workspace::resize(int n, int n_eq, int n_rows) {
  n_ = n;
  n_eq_ = n_eq;
  n_rows_ = n_rows;
  factorization_.resize(n);
  H_factored_.setZero(n, n);
  factor_valid_ = false;
  active_valid_ = false;
  C_.setZero(n_rows, n);
  A_eq_.setZero(n_eq, n);
  Ct_.setZero(n, n_rows);
  At_.setZero(n, n_eq);
  row_scale_.setZero(n_rows);
  for (Eigen::VectorXd* v : {&g_, &x_, &z_, &r_, &u_, &b_}) {
    v->setZero(n);
  }
  s_.setZero(n_rows);
  kkt_work_.setZero(2 * Eigen::Index{n} + n_eq + n_rows);
  active_.assign(n, ConstraintRef{});
  row_side_.assign(n_rows, Side::Inactive);
  bound_side_.assign(n, Side::Inactive);
  warm_rows_.assign(n_rows, Side::Inactive);
  warm_bounds_.assign(n, Side::Inactive);
  eq_dependent_.assign(n_eq, 0);
  result_.x.setZero(n);
  result_.y_eq.setZero(n_eq);
  result_.z_row.setZero(n_rows);
  result_.z_bound.setZero(n);
  result_.active.rows.assign(n_rows, Side::Inactive);
  result_.active.bounds.assign(n, Side::Inactive);
}

template <typename... Args>
void Workspace::fail(Status status, const char* format, Args... args) {
  Message message{};
  std::snprintf(message.data(), message.size(), format, args...);
  result_.status = status;
  result_.set_message(message.data());
}

const Result& Workspace::solve(const Problem& problem, const ActiveSet* warm_start) {
  result_.iterations = 0;
  result_.proximal_iterations = 0;
  result_.factorization_reused = false;
  result_.active_set_reused = false;
  result_.kkt = KktResiduals{};
  result_.set_message("");
  iterations_ = 0;
  Message message{};
  if (!check_problem(problem, message)) {
    result_.status = Status::InvalidInput;
    result_.set_message(message.data());
    return result_;
  }
  const int n = problem.num_variables();
  const int n_eq = problem.num_equalities();
  const int n_rows = problem.num_rows();
  if (n != n_ || n_eq != n_eq_ || n_rows != n_rows_) {
    resize(n, n_eq, n_rows);
  }
  // Copy the warm start first: it may be result_.active, which this solve overwrites.
  const bool warm = warm_start != nullptr &&
                    warm_start->rows.size() == static_cast<std::size_t>(n_rows) &&
                    warm_start->bounds.size() == static_cast<std::size_t>(n);
  for (int i = 0; i < n_rows; ++i) {
    warm_rows_[i] = warm ? warm_start->rows[i] : Side::Inactive;
  }
  for (int i = 0; i < n; ++i) {
    warm_bounds_[i] = warm ? warm_start->bounds[i] : Side::Inactive;
  }
  problem_ = &problem;
  const kernels::Kernels& chosen =
      kernels::select(settings_.kernels == Settings::Kernels::Baseline);
  if (&chosen != &factorization_.kernels()) {
    factorization_.set_kernels(chosen);
    factor_valid_ = false;  // a factor from the other kernels is not reused
  }
  if (!prepare(problem) || !factorize(problem.H)) {
    write_result();
    return result_;
  }
  result_.regularization = rho_;
  run(warm, true);
  if (result_.active_set_reused && result_.status == Status::NumericalFailure) {
    // The updates accumulated since the active set was last entered afresh may have
    // drifted: enter the warm start afresh and solve again.
    iterations_ = 0;
    result_.proximal_iterations = 0;
    result_.set_message("");
    run(warm, false);
  }
  return result_;
}

void Workspace::run(bool warm, bool reuse_active) {
  const Problem& problem = *problem_;
  g_ = problem.g;
  Outcome outcome = start(warm, reuse_active) ? iterate() : Outcome::Infeasible;
  while (rho_ > 0.0 && outcome == Outcome::Converged) {
    write_result();
    if (kkt_satisfied()) {
      break;
    }
    if (result_.proximal_iterations >= settings_.max_proximal_iterations) {
      fail(Status::MaxIterations, "no convergence in %d proximal iterations (rho = %g)",
           settings_.max_proximal_iterations, rho_);
      outcome = Outcome::MaxIterations;
      break;
    }
    ++result_.proximal_iterations;
    g_ = problem.g - rho_ * x_;
    equality_solution();
    drop_negative_multipliers();
    outcome = iterate();
  }
  finish(outcome);
}

bool Workspace::prepare(const Problem& p) {
  const double tol = settings_.primal_tolerance;
  for (int i = 0; i < n_rows_; ++i) {
    if (p.l(i) > p.u(i) || p.l(i) == kInf || p.u(i) == -kInf) {
      fail(Status::Infeasible, "row %d has l = %g > u = %g", i, p.l(i), p.u(i));
      return false;
    }
  }
  for (int i = 0; i < n_; ++i) {
    if (p.lb(i) > p.ub(i) || p.lb(i) == kInf || p.ub(i) == -kInf) {
      fail(Status::Infeasible, "bound %d has lb = %g > ub = %g", i, p.lb(i), p.ub(i));
      return false;
    }
  }
  // The normals (and the factorisation of the active ones) change only with C and A_eq.
  if (n_rows_ > 0 && !same_bits(p.C, C_)) {
    C_ = p.C;
    Ct_ = p.C.transpose();
    for (int i = 0; i < n_rows_; ++i) {
      const double norm = Ct_.col(i).norm();
      row_scale_(i) = norm > 0.0 ? 1.0 / norm : 0.0;
    }
    active_valid_ = false;
  }
  if (n_eq_ > 0 && !same_bits(p.A_eq, A_eq_)) {
    A_eq_ = p.A_eq;
    At_ = p.A_eq.transpose();
    active_valid_ = false;
  }
  for (int i = 0; i < n_rows_; ++i) {
    if (row_scale_(i) == 0.0 && (exceeds(p.l(i), p.l(i), tol) || exceeds(-p.u(i), p.u(i), tol))) {
      fail(Status::Infeasible, "row %d is zero but 0 is not in [l, u] = [%g, %g]", i, p.l(i),
           p.u(i));
      return false;
    }
  }
  return true;
}

bool Workspace::factorize(const Eigen::MatrixXd& H) {
  if (factor_valid_ && same_bits(H, H_factored_)) {
    result_.factorization_reused = true;
    return true;
  }
  H_factored_ = H;
  active_valid_ = false;
  const double scale = n_ > 0 ? std::max(1.0, H.diagonal().maxCoeff()) : 1.0;
  rho_ = 0.0;
  factor_valid_ = factorization_.factor(H, 0.0, settings_.pivot_tolerance * scale);
  if (!factor_valid_) {
    rho_ = settings_.regularization * scale;
    factor_valid_ = factorization_.factor(H, rho_, 0.1 * rho_);
  }
  if (!factor_valid_) {
    fail(Status::InvalidInput, "H is not positive semidefinite: Cholesky of H + %g I breaks down",
         rho_);
  }
  return factor_valid_;
}

bool Workspace::start(bool warm, bool reuse_active) {
  result_.active_set_reused = reuse_active && warm && active_valid_ && warm_start_is_active_set();
  if (result_.active_set_reused) {
    // Same H, A_eq and C, and the warm start is the active set in the factorisation:
    // keep J and R; only the right-hand sides change.
    for (int j = 0; j < factorization_.size(); ++j) {
      b_(j) = rhs(active_[j]);
    }
  } else {
    enter_afresh(warm);
  }
  equality_solution();
  for (int i = 0; i < n_eq_; ++i) {
    const double residual = normal_dot({Kind::Equality, i}, x_) - problem_->b_eq(i);
    if (eq_dependent_[i] != 0 &&
        exceeds(std::abs(residual), problem_->b_eq(i), settings_.primal_tolerance)) {
      fail(Status::Infeasible, "equality %d is inconsistent with the others (residual %g)", i,
           residual);
      return false;
    }
  }
  drop_negative_multipliers();
  return true;
}

void Workspace::enter_afresh(bool warm) {
  factorization_.reset();
  std::fill(row_side_.begin(), row_side_.end(), Side::Inactive);
  std::fill(bound_side_.begin(), bound_side_.end(), Side::Inactive);
  for (int i = 0; i < n_eq_; ++i) {
    eq_dependent_[i] = add_to_factorization({Kind::Equality, i}) ? 0 : 1;
  }
  if (warm) {
    const Problem& p = *problem_;
    for (int i = 0; i < n_rows_; ++i) {
      if (row_scale_(i) == 0.0 || warm_rows_[i] == Side::Inactive) {
        continue;
      }
      const bool lower = warm_rows_[i] == Side::Lower;
      if (std::isfinite(lower ? p.l(i) : p.u(i))) {
        add_to_factorization({lower ? Kind::RowLower : Kind::RowUpper, i});
      }
    }
    for (int i = 0; i < n_; ++i) {
      if (warm_bounds_[i] == Side::Inactive) {
        continue;
      }
      const bool lower = warm_bounds_[i] == Side::Lower;
      if (std::isfinite(lower ? p.lb(i) : p.ub(i))) {
        add_to_factorization({lower ? Kind::BoundLower : Kind::BoundUpper, i});
      }
    }
  }
  active_valid_ = true;
}

bool Workspace::warm_start_is_active_set() const {
  const Problem& p = *problem_;
  for (int i = 0; i < n_rows_; ++i) {
    const Side side = row_side_[i];
    if (warm_rows_[i] != side ||
        (side != Side::Inactive && !std::isfinite(side == Side::Lower ? p.l(i) : p.u(i)))) {
      return false;
    }
  }
  for (int i = 0; i < n_; ++i) {
    const Side side = bound_side_[i];
    if (warm_bounds_[i] != side ||
        (side != Side::Inactive && !std::isfinite(side == Side::Lower ? p.lb(i) : p.ub(i)))) {
      return false;
    }
  }
  return true;
}

bool Workspace::add_to_factorization(ConstraintRef c) {
  compute_d(c);
  if (factorization_.dependent(settings_.dependency_tolerance)) {
    return false;
  }
  const int q = factorization_.size();
  factorization_.add();
  active_[q] = c;
  b_(q) = rhs(c);
  set_side(c, c.kind == Kind::Equality ? Side::Inactive : side_of(c.kind));
  return true;
}

void Workspace::equality_solution() {
  factorization_.equality_solution(g_, b_, x_, u_);
}

void Workspace::drop_negative_multipliers() {
  for (;;) {
    int k = -1;
    double most_negative = 0.0;
    for (int j = 0; j < factorization_.size(); ++j) {
      if (active_[j].kind != Kind::Equality && u_(j) < most_negative) {
        most_negative = u_(j);
        k = j;
      }
    }
    if (k < 0) {
      return;
    }
    remove_active(k);
    ++iterations_;
    equality_solution();
  }
}

Workspace::Outcome Workspace::iterate() {
  for (;;) {
    ConstraintRef p;
    if (!find_violated(p)) {
      // Recompute x and u from the factorisation to remove the drift of the updates.
      equality_solution();
      if (!find_violated(p)) {
        return Outcome::Converged;
      }
    }
    const Outcome outcome = add_violated(p);
    if (outcome != Outcome::Converged) {
      return outcome;
    }
  }
}

bool Workspace::find_violated(ConstraintRef& violated) {
  const Problem& p = *problem_;
  const double tol = settings_.primal_tolerance;
  double best = 0.0;
  bool found = false;
  const auto consider = [&](ConstraintRef c, double violation, double side, double scale) {
    if (exceeds(violation, side, tol) && violation * scale > best) {
      best = violation * scale;
      violated = c;
      found = true;
    }
  };
  if (n_rows_ > 0) {
    factorization_.kernels().gemv_t(Ct_.data(), static_cast<int>(Ct_.outerStride()), n_, n_rows_,
                                    x_.data(), s_.data());
  }
  for (int i = 0; i < n_rows_; ++i) {
    if (row_side_[i] == Side::Inactive && row_scale_(i) > 0.0) {
      consider({Kind::RowLower, i}, p.l(i) - s_(i), p.l(i), row_scale_(i));
      consider({Kind::RowUpper, i}, s_(i) - p.u(i), p.u(i), row_scale_(i));
    }
  }
  for (int i = 0; i < n_; ++i) {
    if (bound_side_[i] == Side::Inactive) {
      consider({Kind::BoundLower, i}, p.lb(i) - x_(i), p.lb(i), 1.0);
      consider({Kind::BoundUpper, i}, x_(i) - p.ub(i), p.ub(i), 1.0);
    }
  }
  return found;
}

Workspace::Outcome Workspace::add_violated(ConstraintRef p) {
  double u_plus = 0.0;
  for (;;) {
    if (iterations_ >= settings_.max_iterations) {
      fail(Status::MaxIterations, "no convergence in %d active-set changes",
           settings_.max_iterations);
      return Outcome::MaxIterations;
    }
    compute_d(p);
    const int q = factorization_.size();
    const double zn = factorization_.directions(z_, r_);
    const bool dependent = factorization_.dependent(settings_.dependency_tolerance);
    // Partial (dual) step: the largest t keeping the inequality multipliers u - t r >= 0.
    double t_partial = kInf;
    int k = -1;
    for (int j = 0; j < q; ++j) {
      if (active_[j].kind != Kind::Equality && r_(j) > 0.0) {
        const double ratio = std::max(0.0, u_(j) / r_(j));
        if (ratio < t_partial) {
          t_partial = ratio;
          k = j;
        }
      }
    }
    // Full (primal) step: the t that makes p hold with equality along z.
    double t_full = kInf;
    if (!dependent) {
      const double slack = normal_dot(p, x_) - rhs(p);
      t_full = std::max(0.0, -slack / zn);
    }
    const double t = std::min(t_partial, t_full);
    if (!std::isfinite(t)) {
      fail(Status::Infeasible,
           "constraint %d (kind %d) is violated and no step can satisfy it together with the "
           "active ones",
           p.index, static_cast<int>(p.kind));
      return Outcome::Infeasible;
    }
    if (!dependent) {
      x_ += t * z_;
    }
    u_.head(q) -= t * r_.head(q);
    u_plus += t;
    ++iterations_;
    if (t_full <= t_partial) {
      factorization_.add();
      active_[q] = p;
      u_(q) = u_plus;
      b_(q) = rhs(p);
      set_side(p, side_of(p.kind));
      return Outcome::Converged;
    }
    remove_active(k);
  }
}

void Workspace::remove_active(int k) {
  const int q = factorization_.size();
  set_side(active_[k], Side::Inactive);
  factorization_.remove(k);
  for (int j = k; j + 1 < q; ++j) {
    active_[j] = active_[j + 1];
    u_(j) = u_(j + 1);
    b_(j) = b_(j + 1);
  }
}

bool Workspace::kkt_satisfied() const {
  const KktResiduals& kkt = result_.kkt;
  const double tol = settings_.kkt_tolerance;
  return result_.x.allFinite() && kkt.stationarity <= tol && kkt.primal <= tol &&
         kkt.dual_sign <= tol && kkt.complementarity <= tol;
}

void Workspace::write_result() {
  const Problem& p = *problem_;
  result_.x = x_;
  result_.y_eq.setZero();
  result_.z_row.setZero();
  result_.z_bound.setZero();
  for (int j = 0; j < factorization_.size(); ++j) {
    const ConstraintRef c = active_[j];
    const double u = u_(j);
    switch (c.kind) {
      case Kind::Equality:
        result_.y_eq(c.index) = -u;
        break;
      case Kind::RowLower:
        result_.z_row(c.index) = -u;
        break;
      case Kind::RowUpper:
        result_.z_row(c.index) = u;
        break;
      case Kind::BoundLower:
        result_.z_bound(c.index) = -u;
        break;
      case Kind::BoundUpper:
        result_.z_bound(c.index) = u;
        break;
    }
  }
  std::copy(row_side_.begin(), row_side_.end(), result_.active.rows.begin());
  std::copy(bound_side_.begin(), bound_side_.end(), result_.active.bounds.begin());
  result_.iterations = iterations_;
  auto Hx = kkt_work_.head(n_);
  Hx.noalias() = p.H * x_;
  result_.objective = 0.5 * x_.dot(Hx) + p.g.dot(x_);
  result_.kkt = kkt_residuals(p, result_, kkt_work_);
}

void Workspace::finish(Outcome outcome) {
  write_result();
  if (outcome == Outcome::Infeasible) {
    result_.status = Status::Infeasible;
  } else if (outcome == Outcome::MaxIterations) {
    result_.status = Status::MaxIterations;
  } else if (!kkt_satisfied()) {
    fail(Status::NumericalFailure, "KKT residual %.3g above tolerance %.3g", result_.kkt.max(),
         settings_.kkt_tolerance);
  } else {
    result_.status = Status::Optimal;
  }
}

double Workspace::normal_dot(ConstraintRef c, const Eigen::VectorXd& v) const {
  switch (c.kind) {
    case Kind::Equality:
      return At_.col(c.index).dot(v);
    case Kind::RowLower:
      return Ct_.col(c.index).dot(v);
    case Kind::RowUpper:
      return -Ct_.col(c.index).dot(v);
    case Kind::BoundLower:
      return v(c.index);
    case Kind::BoundUpper:
      return -v(c.index);
  }
  return 0.0;
}

double Workspace::rhs(ConstraintRef c) const {
  const Problem& p = *problem_;
  switch (c.kind) {
    case Kind::Equality:
      return p.b_eq(c.index);
    case Kind::RowLower:
      return p.l(c.index);
    case Kind::RowUpper:
      return -p.u(c.index);
    case Kind::BoundLower:
      return p.lb(c.index);
    case Kind::BoundUpper:
      return -p.ub(c.index);
  }
  return 0.0;
}

void Workspace::compute_d(ConstraintRef c) {
  switch (c.kind) {
    case Kind::Equality:
      factorization_.set_normal(At_.col(c.index), 1.0);
      break;
    case Kind::RowLower:
      factorization_.set_normal(Ct_.col(c.index), 1.0);
      break;
    case Kind::RowUpper:
      factorization_.set_normal(Ct_.col(c.index), -1.0);
      break;
    case Kind::BoundLower:
      factorization_.set_unit_normal(c.index, 1.0);
      break;
    case Kind::BoundUpper:
      factorization_.set_unit_normal(c.index, -1.0);
      break;
  }
}

void Workspace::set_side(ConstraintRef c, Side side) {
  if (c.kind == Kind::RowLower || c.kind == Kind::RowUpper) {
    row_side_[c.index] = side;
  } else if (c.kind == Kind::BoundLower || c.kind == Kind::BoundUpper) {
    bound_side_[c.index] = side;
  }
}

}  // namespace odilab::controller::qp
