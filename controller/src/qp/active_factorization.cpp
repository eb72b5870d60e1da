#include "active_factorization.hpp"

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
}

bool ActiveFactorization::factor(const Eigen::MatrixXd& H, double rho, double pivot_floor) {
  // Right-looking Cholesky on the lower triangle, column by column.
  L_.triangularView<Eigen::Lower>() = H.triangularView<Eigen::Lower>();
  L_.diagonal().array() += rho;
  for (int j = 0; j < n_; ++j) {
    const double pivot = L_(j, j);
    if (!(pivot > pivot_floor) || !std::isfinite(pivot)) {
      return false;
    }
    const double ljj = std::sqrt(pivot);
    L_(j, j) = ljj;
    const int below = n_ - j - 1;
    L_.col(j).tail(below) /= ljj;
    for (int k = j + 1; k < n_; ++k) {
      const int len = n_ - k;
      L_.col(k).tail(len) -= L_(k, j) * L_.col(j).tail(len);
    }
  }
  // J0 = L^-T is upper triangular; column j solves L' y = e_j by back substitution.
  J0_.setZero();
  for (int j = 0; j < n_; ++j) {
    J0_(j, j) = 1.0 / L_(j, j);
    for (int i = j - 1; i >= 0; --i) {
      const int len = j - i;
      const double s = L_.col(i).segment(i + 1, len).dot(J0_.col(j).segment(i + 1, len));
      J0_(i, j) = -s / L_(i, i);
    }
  }
  return true;
}

void ActiveFactorization::reset() {
  J_ = J0_;
  q_ = 0;
}

double ActiveFactorization::directions(Eigen::VectorXd& z, Eigen::VectorXd& r) const {
  const int free = n_ - q_;
  z.noalias() = J_.rightCols(free) * d_.tail(free);
  r.head(q_) = d_.head(q_);
  R_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>().solveInPlace(r.head(q_));
  return d_.tail(free).squaredNorm();
}

bool ActiveFactorization::dependent(double tolerance) const {
  const double free_norm = d_.tail(n_ - q_).norm();
  return !(free_norm > tolerance * d_.norm());
}

void ActiveFactorization::add() {
  // One Householder reflection P maps d2 onto beta e1; J2 <- J2 P keeps J'n = [d1; beta; 0].
  const int free = n_ - q_;
  double tau = 0.0;
  double beta = 0.0;
  auto d2 = d_.tail(free);
  d2.makeHouseholderInPlace(tau, beta);
  J_.rightCols(free).applyHouseholderOnTheRight(d2.tail(free - 1), tau, w_.data());
  d_(q_) = beta;
  R_.col(q_).head(q_ + 1) = d_.head(q_ + 1);
  ++q_;
}

void ActiveFactorization::remove(int k) {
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
  const int free = n_ - q_;
  const auto R = R_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>();
  v_.head(q_) = b.head(q_);
  R.transpose().solveInPlace(v_.head(q_));
  w_.noalias() = J_.transpose() * g;
  x.noalias() = J_.leftCols(q_) * v_.head(q_);
  x.noalias() -= J_.rightCols(free) * w_.tail(free);
  u.head(q_) = v_.head(q_) + w_.head(q_);
  R.solveInPlace(u.head(q_));
}

}  // namespace odilab::controller::qp
