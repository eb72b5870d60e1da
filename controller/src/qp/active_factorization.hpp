#pragma once

// Cholesky factor of H and the Goldfarb-Idnani factorisation of the active normals:
// J = L^-T Q and upper-triangular R with L^-1 N = Q [R; 0] (N: n x q active normals).
//
// add() defers its reflection: up to kernels::kBlockWidth of them wait in compact WY form,
// Q_b = I - V T V' (Schreiber and Van Loan 1989), applied to each new d at once and to J
// as two matrix products (one pass over J for the block instead of two per reflection)
// when the block is full or J itself is needed (directions, remove, equality_solution).

#include <Eigen/Core>

#include "dense_kernels.hpp"

namespace odilab::controller::qp {

class ActiveFactorization {
 public:
  void resize(int n);

  // The level-2 kernels used from now on (default: kernels::select(false)).
  void set_kernels(const kernels::Kernels& k) { kernels_ = &k; }
  const kernels::Kernels& kernels() const { return *kernels_; }

  // Factors H + rho I = L L' and stores J0 = L^-T. Returns false when a pivot is below
  // pivot_floor (then the factor is unusable).
  bool factor(const Eigen::MatrixXd& H, double rho, double pivot_floor);

  // Empties the active set: J = J0, q = 0.
  void reset();

  int size() const { return q_; }

  // d = sign J'n of a candidate normal n, consumed by directions(), dependent() and add().
  void set_normal(const Eigen::Ref<const Eigen::VectorXd>& normal, double sign);
  // The same for the unit normal sign e_i (a bound): d = sign J(i, :)'.
  void set_unit_normal(int i, double sign);

  // From d: z = J2 d2 (primal direction, n) and r = R^-1 d1 (dual direction, q entries).
  // Returns |d2|^2 (= n'z).
  double directions(Eigen::VectorXd& z, Eigen::VectorXd& r);

  // True when the normal behind d is (to `tolerance`, relative) in the span of the active
  // normals in the metric of H^-1.
  bool dependent(double tolerance) const;

  // Appends the normal behind d to the active set (reflecting d2 onto its first entry);
  // overwrites d.
  void add();

  // Removes active constraint k (0 <= k < q), restoring R to triangular form.
  void remove(int k);

  // Minimiser of 0.5 x'(H + rho I)x + g'x on {N'x = b}: x = J1 R^-T b - J2 J2' g, and its
  // multipliers u = R^-1 (R^-T b + J1' g), so that (H + rho I)x + g = N u.
  // b holds q entries; u receives q entries.
  void equality_solution(const Eigen::VectorXd& g, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                         Eigen::VectorXd& u);

 private:
  static constexpr int kBlock = kernels::kBlockWidth;

  // d(first:) <- Q_b' d(first:) for the pending reflections.
  void apply_pending_to_d();
  // J(:, first:) <- J(:, first:) Q_b; empties the block.
  void flush();

  const kernels::Kernels* kernels_ = &kernels::select(false);
  int n_ = 0;
  int q_ = 0;
  Eigen::MatrixXd L_;
  Eigen::MatrixXd J0_;
  Eigen::MatrixXd J_;
  Eigen::MatrixXd R_;
  Eigen::VectorXd d_;
  Eigen::VectorXd v_;
  Eigen::VectorXd w_;
  // Pending reflections k = 0..pending_-1 act on columns first_ + k.. of J: unit
  // lower-trapezoidal V (n - first_ rows, zero past pending_), upper-triangular T.
  int first_ = 0;
  int pending_ = 0;
  Eigen::MatrixXd V_;
  Eigen::MatrixXd T_;
  Eigen::MatrixXd W_;
  Eigen::MatrixXd WT_;
  Eigen::VectorXd t_;
  Eigen::VectorXd y_;
};

}  // namespace odilab::controller::qp
