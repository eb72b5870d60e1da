#include "active_factorization.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Householder>
#include <Eigen/Jacobi>

namespace odilab::controller::qp {

void ActiveFactorization::resize(int n) {
  n_ = n;
  q_ = 0;
  L_.setZero(n, n);
  J0_.setZero(n, n);
  J_.setZero(n, n);
  R_.setZero(n, n);
  d_.setZero(n);
  v_.setZero(n);
  w_.setZero(n);
  first_ = 0;
  pending_ = 0;
  V_.setZero(n, kBlock);
  T_.setZero(kBlock, kBlock);
  W_.setZero(n, kBlock);
  WT_.setZero(n, kBlock);
  t_.setZero(kBlock);
  y_.setZero(kBlock);
}

bool ActiveFactorization::factor(const Eigen::MatrixXd& H, double rho, double pivot_floor) {
  const kernels::Kernels& k = *kernels_;
  const int ld = static_cast<int>(L_.outerStride());
  // Right-looking Cholesky of A = H + rho I in panels of kBlock columns: factor the panel,
  // then A22 -= L21 L21' for the trailing block as one matrix product (the kernel updates
  // the whole square; only the lower triangle is read later).
  L_.triangularView<Eigen::Lower>() = H.triangularView<Eigen::Lower>();
  L_.diagonal().array() += rho;
  for (int j0 = 0; j0 < n_; j0 += kBlock) {
    const int end = std::min(j0 + kBlock, n_);
    for (int c = j0; c < end; ++c) {
      const double pivot = L_(c, c);
      if (!(pivot > pivot_floor) || !std::isfinite(pivot)) {
        return false;
      }
      const double lcc = std::sqrt(pivot);
      L_(c, c) = lcc;
      L_.col(c).tail(n_ - c - 1) /= lcc;
      for (int e = c + 1; e < end; ++e) {
        L_.col(e).tail(n_ - e) -= L_(e, c) * L_.col(c).tail(n_ - e);
      }
    }
    const int m = n_ - end;
    if (m > 0) {
      k.gemm_t4_sub(&L_(end, end), ld, m, m, &L_(end, j0), ld, &L_(end, j0), ld);
    }
  }
  // J0 = L^-T (upper triangular) column by column: column c is row c of X = L^-1, so
  // J0(:c, c) /= L_cc, then the later columns get J0(:c, e) -= J0(:c, c) L(e, c); the
  // columns past a panel of kBlock get that panel's update as one matrix product.
  J0_.setIdentity();
  for (int j0 = 0; j0 < n_; j0 += kBlock) {
    const int end = std::min(j0 + kBlock, n_);
    for (int c = j0; c < end; ++c) {
      J0_.col(c).head(c + 1) /= L_(c, c);
      for (int e = c + 1; e < end; ++e) {
        J0_.col(e).head(c + 1) -= L_(e, c) * J0_.col(c).head(c + 1);
      }
    }
    const int m = n_ - end;
    if (m > 0) {
      k.gemm_t4_sub(&J0_(0, end), ld, end, m, &J0_(0, j0), ld, &L_(end, j0), ld);
    }
  }
  return true;
}

void ActiveFactorization::reset() {
  J_ = J0_;
  q_ = 0;
  pending_ = 0;
}

void ActiveFactorization::set_normal(const Eigen::Ref<const Eigen::VectorXd>& normal, double sign) {
  kernels_->gemv_t(J_.data(), static_cast<int>(J_.outerStride()), n_, n_, normal.data(), d_.data());
  if (sign < 0.0) {
    d_ = -d_;
  }
  apply_pending_to_d();
}

void ActiveFactorization::set_unit_normal(int i, double sign) {
  d_ = sign * J_.row(i).transpose();
  apply_pending_to_d();
}

void ActiveFactorization::apply_pending_to_d() {
  if (pending_ == 0) {
    return;
  }
  // Q_b' d = d - V (T' (V' d)).
  const int m = n_ - first_;
  const int ldv = static_cast<int>(V_.outerStride());
  double* d = d_.data() + first_;
  kernels_->gemv_t(V_.data(), ldv, m, pending_, d, t_.data());
  for (int k = pending_ - 1; k >= 0; --k) {
    double sum = 0.0;
    for (int j = 0; j <= k; ++j) {
      sum += T_(j, k) * t_(j);
    }
    y_(k) = -sum;
  }
  kernels_->gemv_add(V_.data(), ldv, m, pending_, y_.data(), d);
}

void ActiveFactorization::flush() {
  if (pending_ == 0) {
    return;
  }
  const int m = n_ - first_;
  const int ld = static_cast<int>(J_.outerStride());
  double* J = J_.data() + static_cast<Eigen::Index>(first_) * ld;
  if (pending_ == 1) {
    // J <- J (I - tau v v'): w = J v, then J -= (tau w) v'.
    w_.setZero();
    kernels_->gemv_add(J, ld, n_, m, V_.data(), w_.data());
    w_ *= T_(0, 0);
    kernels_->rank1_sub(J, ld, n_, m, w_.data(), V_.data());
  } else {
    // J <- J - (J V) T V' (the columns of V and T past pending_ are zero).
    const int ldv = static_cast<int>(V_.outerStride());
    kernels_->gemm_n4(J, ld, n_, m, V_.data(), ldv, W_.data(), static_cast<int>(W_.outerStride()));
    for (int k = 0; k < kBlock; ++k) {
      WT_.col(k) = T_(0, k) * W_.col(0);
      for (int j = 1; j <= k; ++j) {
        WT_.col(k) += T_(j, k) * W_.col(j);
      }
    }
    kernels_->gemm_t4_sub(J, ld, n_, m, WT_.data(), static_cast<int>(WT_.outerStride()), V_.data(),
                          ldv);
  }
  pending_ = 0;
}

double ActiveFactorization::directions(Eigen::VectorXd& z, Eigen::VectorXd& r) {
  flush();
  const int free = n_ - q_;
  z.setZero();
  if (free > 0) {
    kernels_->gemv_add(&J_(0, q_), static_cast<int>(J_.outerStride()), n_, free, &d_(q_), z.data());
  }
  r.head(q_) = d_.head(q_);
  R_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>().solveInPlace(r.head(q_));
  return d_.tail(free).squaredNorm();
}

bool ActiveFactorization::dependent(double tolerance) const {
  const double free_norm = d_.tail(n_ - q_).norm();
  return !(free_norm > tolerance * d_.norm());
}

void ActiveFactorization::add() {
  // One Householder reflection P = I - tau v v' (v = [1; essential]) maps d2 onto beta e1;
  // J2 <- J2 P keeps J'n = [d1; beta; 0]. P joins the pending block: Q_b P = I - V T V'
  // with v as the new column of V and (-tau T V'v; tau) as the new column of T.
  if (pending_ == 0) {
    first_ = q_;
    V_.setZero();
    T_.setZero();
  }
  const int free = n_ - q_;
  const int m = n_ - first_;
  const int k = pending_;
  double tau = 0.0;
  double beta = 0.0;
  auto d2 = d_.tail(free);
  d2.makeHouseholderInPlace(tau, beta);
  auto v = V_.col(k).head(m);
  v(k) = 1.0;
  v.tail(free - 1) = d2.tail(free - 1);
  if (k > 0) {
    kernels_->gemv_t(V_.data(), static_cast<int>(V_.outerStride()), m, k, v.data(), t_.data());
    for (int i = 0; i < k; ++i) {
      double sum = 0.0;
      for (int j = i; j < k; ++j) {
        sum += T_(i, j) * t_(j);
      }
      T_(i, k) = -tau * sum;
    }
  }
  T_(k, k) = tau;
  ++pending_;
  d_(q_) = beta;
  R_.col(q_).head(q_ + 1) = d_.head(q_ + 1);
  ++q_;
  if (pending_ == kBlock) {
    flush();
  }
}

void ActiveFactorization::remove(int k) {
  flush();
  for (int c = k; c + 1 < q_; ++c) {
    R_.col(c).head(c + 2) = R_.col(c + 1).head(c + 2);
  }
  Eigen::JacobiRotation<double> rotation;
  for (int j = k; j + 1 < q_; ++j) {
    double r = 0.0;
    rotation.makeGivens(R_(j, j), R_(j + 1, j), &r);
    const int cols = q_ - 1 - j;
    R_.middleCols(j, cols).applyOnTheLeft(j, j + 1, rotation.adjoint());
    R_(j, j) = r;
    R_(j + 1, j) = 0.0;
    J_.applyOnTheRight(j, j + 1, rotation);
  }
  R_.col(q_ - 1).setZero();
  --q_;
}

void ActiveFactorization::equality_solution(const Eigen::VectorXd& g, const Eigen::VectorXd& b,
                                            Eigen::VectorXd& x, Eigen::VectorXd& u) {
  flush();
  const int free = n_ - q_;
  const int ld = static_cast<int>(J_.outerStride());
  const auto R = R_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>();
  v_.head(q_) = b.head(q_);
  R.transpose().solveInPlace(v_.head(q_));
  kernels_->gemv_t(J_.data(), ld, n_, n_, g.data(), w_.data());
  u.head(q_) = v_.head(q_) + w_.head(q_);
  R.solveInPlace(u.head(q_));
  // x = J1 v - J2 w2.
  v_.tail(free) = -w_.tail(free);
  x.setZero();
  kernels_->gemv_add(J_.data(), ld, n_, n_, v_.data(), x.data());
}

}  // namespace odilab::controller::qp
