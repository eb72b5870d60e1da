#pragma once

/// @file
/// Dense dual active-set QP solver (Goldfarb & Idnani 1983, "A numerically stable dual
/// method for solving strictly convex quadratic programs", Math. Programming 27:1-33).
///
/// The solver keeps H = L L' (Cholesky), J = L^-T Q and an upper-triangular R with
/// L^-1 N = Q [R; 0] for the normals N of the active constraints; Givens rotations update
/// J and R when a constraint enters or leaves. Equalities enter first and never leave.
/// Starting from the unconstrained minimum (or from a warm-start active set), it adds the
/// most violated side, taking partial steps that drop constraints whose multiplier would
/// turn negative, until no side is violated; a violated side that no step can satisfy
/// proves infeasibility. Rows and bounds are separate constraint sets, at most one side of
/// each is active. See docs/qp.md.

#include <memory>

#include "odilab/controller/qp/problem.hpp"
#include "odilab/controller/qp/result.hpp"
#include "odilab/controller/qp/settings.hpp"

namespace odilab::controller::qp {

class Workspace;

/// Solves qp::Problem instances, keeping its workspace between solves.
///
/// Usage per control tick: `reserve(n, n_eq, n_rows)` once, then
/// `const Result& r = solver.solve(problem, solver.result().active)`. After reserve()
/// with the problem's dimensions, solve() does not allocate on the heap. When H equals
/// (bit for bit) the H of the previous solve, its factorisation is reused; when C and A_eq
/// are unchanged too and the warm start is the previous result().active, the factorisation
/// of the active set is kept as well (Result::active_set_reused). Not thread safe; use one
/// Solver per thread.
class Solver {
 public:
  explicit Solver(const Settings& settings = {});
  ~Solver();
  Solver(Solver&&) noexcept;
  Solver& operator=(Solver&&) noexcept;
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  /// Sizes the workspace and the result for problems with n variables, n_eq equalities
  /// and n_rows rows. solve() of other dimensions re-sizes them (and allocates).
  void reserve(int n, int n_eq, int n_rows);

  /// Solves from the unconstrained minimum (cold start). Never throws for bad data:
  /// wrong dimensions or NaN give Status::InvalidInput with a message.
  const Result& solve(const Problem& problem);

  /// Solves starting from the active sides in `warm_start` (which may be result().active;
  /// entries beyond the problem's sizes, or a set of the wrong size, are ignored). The
  /// start keeps the linearly independent sides with nonnegative multipliers, then the
  /// dual iterations continue as from a cold start; the solution is the same.
  const Result& solve(const Problem& problem, const ActiveSet& warm_start);

  /// The result of the last solve.
  const Result& result() const;

  const Settings& settings() const;
  void set_settings(const Settings& settings);

  /// The kernels solve() runs with these settings on this CPU: "avx2" (AVX2 with FMA) or
  /// "baseline" (x86-64 SSE2); see Settings::kernels.
  const char* kernels() const;

 private:
  std::unique_ptr<Workspace> workspace_;
};

}  // namespace odilab::controller::qp
