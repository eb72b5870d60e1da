#pragma once

// The state of qp::Solver between and during solves: settings, result, the Cholesky and
// active-set factorisation, and every buffer solve() needs (sized by resize()).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "active_factorization.hpp"
#include "odilab/controller/qp/problem.hpp"
#include "odilab/controller/qp/result.hpp"
#include "odilab/controller/qp/settings.hpp"

namespace odilab::controller::qp {

// One side of one constraint, written n'x >= b (equalities n'x = b).
enum class Kind : std::int8_t { Equality, RowLower, RowUpper, BoundLower, BoundUpper };

struct ConstraintRef {
  Kind kind = Kind::Equality;
  int index = 0;
};

class Workspace {
 public:
  explicit Workspace(const Settings& settings) : settings_(settings) {}

  void resize(int n, int n_eq, int n_rows);
  const Result& solve(const Problem& problem, const ActiveSet* warm_start);

  Settings settings_;
  Result result_;

 private:
  enum class Outcome { Converged, Infeasible, MaxIterations };

  bool prepare(const Problem& problem);
  bool factorize(const Eigen::MatrixXd& H);
  void run(bool warm, bool reuse_active);
  bool start(bool warm, bool reuse_active);
  void enter_afresh(bool warm);
  bool warm_start_is_active_set() const;
  bool add_to_factorization(ConstraintRef c);
  void drop_negative_multipliers();
  void equality_solution();
  Outcome iterate();
  bool find_violated(ConstraintRef& violated);
  Outcome add_violated(ConstraintRef p);
  void remove_active(int k);
  bool kkt_satisfied() const;
  void write_result();
  void finish(Outcome outcome);
  template <typename... Args>
  void fail(Status status, const char* format, Args... args);

  double normal_dot(ConstraintRef c, const Eigen::VectorXd& v) const;
  double rhs(ConstraintRef c) const;
  void compute_d(ConstraintRef c);
  void set_side(ConstraintRef c, Side side);

  const Problem* problem_ = nullptr;
  int n_ = -1;
  int n_eq_ = -1;
  int n_rows_ = -1;

  ActiveFactorization factorization_;
  Eigen::MatrixXd H_factored_;  // H of the current factorisation
  bool factor_valid_ = false;
  double rho_ = 0.0;
  // factorization_ holds the normals of active_ (the sides in row_side_ and bound_side_,
  // and the independent equalities) for the current factor of H and for Ct_ and At_.
  bool active_valid_ = false;

  Eigen::MatrixXd C_;  // C and A_eq of Ct_, At_ and row_scale_
  Eigen::MatrixXd A_eq_;
  Eigen::MatrixXd Ct_;         // C' (n x n_rows), columns contiguous
  Eigen::MatrixXd At_;         // A_eq' (n x n_eq)
  Eigen::VectorXd row_scale_;  // 1 / |C_i|, 0 for a zero row
  Eigen::VectorXd g_;          // g - rho x_k (proximal cost)
  Eigen::VectorXd x_;
  Eigen::VectorXd s_;  // C x
  Eigen::VectorXd z_;  // primal step direction
  Eigen::VectorXd r_;  // dual step direction (q entries)
  Eigen::VectorXd u_;  // multipliers of the active constraints (q entries)
  Eigen::VectorXd b_;  // right-hand sides of the active constraints (q entries)
  Eigen::VectorXd kkt_work_;
  std::vector<ConstraintRef> active_;  // q entries used, capacity n
  std::vector<Side> row_side_;
  std::vector<Side> bound_side_;
  std::vector<Side> warm_rows_;
  std::vector<Side> warm_bounds_;
  std::vector<std::uint8_t> eq_dependent_;  // equality left out as linearly dependent
  int iterations_ = 0;
};

}  // namespace odilab::controller::qp
