#pragma once

// Cholesky factor of H and the Goldfarb-Idnani factorisation of the active normals:
// J = L^-T Q and upper-triangular R with L^-1 N = Q [R; 0] (N: n x q active normals).

#include <Eigen/Core>

namespace odilab::controller::qp {

class ActiveFactorization {
 public:
  void resize(int n);

  // Factors H + rho I = L L' and stores J0 = L^-T. Returns false when a pivot is below
  // pivot_floor (then the factor is unusable).
  bool factor(const Eigen::MatrixXd& H, double rho, double pivot_floor);

  // Empties the active set: J = J0, q = 0.
  void reset();

  int size() const { return q_; }
  const Eigen::MatrixXd& J() const { return J_; }

  // d = J' n of the candidate normal; filled by the caller, consumed by add().
  Eigen::VectorXd& d() { return d_; }

  // From d: z = J2 d2 (primal direction, n) and r = R^-1 d1 (dual direction, q entries).
  // Returns |d2|^2 (= n'z).
  double directions(Eigen::VectorXd& z, Eigen::VectorXd& r) const;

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
  int n_ = 0;
  int q_ = 0;
  Eigen::MatrixXd L_;
  Eigen::MatrixXd J0_;
  Eigen::MatrixXd J_;
  Eigen::MatrixXd R_;
  Eigen::VectorXd d_;
  Eigen::VectorXd v_;
  Eigen::VectorXd w_;
};

}  // namespace odilab::controller::qp
