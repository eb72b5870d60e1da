#pragma once

/// @file
/// Tuning parameters of qp::Solver, with their defaults.

namespace odilab::controller::qp {

/// Settings of the dual active-set solver. The defaults suit well-scaled control QPs
/// (entries of H, C and the sides of order 1e-3 to 1e3).
struct Settings {
  /// Maximum number of active-set changes (additions plus removals) per solve, counting
  /// every proximal outer iteration. Reaching it gives Status::MaxIterations.
  int max_iterations = 1000;

  /// A side is violated when `side - n'x > primal_tolerance * max(1, |side|)`.
  double primal_tolerance = 1e-10;

  /// A new constraint whose normal n satisfies `|Z'L^-1 n| <= dependency_tolerance *
  /// |L^-1 n|` (Z spanning the free directions) is linearly dependent on the active ones.
  double dependency_tolerance = 1e-10;

  /// Cholesky of H is accepted when every pivot (diagonal of L squared) is at least
  /// `pivot_tolerance * max(1, max_i H_ii)`; otherwise H is only semidefinite.
  double pivot_tolerance = 1e-10;

  /// For a semidefinite H the solver factors `H + rho I` with
  /// `rho = regularization * max(1, max_i H_ii)` and removes the bias by proximal-point
  /// iterations (each one a warm-started QP with cost `0.5 x'(H + rho I)x + (g - rho x_k)'x`).
  double regularization = 1e-8;

  /// Maximum number of proximal-point iterations for a semidefinite H; not converging
  /// within them gives Status::MaxIterations.
  int max_proximal_iterations = 200;

  /// Optimal is declared only when every scaled KKT residual (see KktResiduals) of the
  /// original problem is at most this; otherwise the status is NumericalFailure.
  double kkt_tolerance = 1e-8;

  /// Instruction set of the solver's own dense kernels (the Cholesky factor of H, J'n for
  /// each constraint, the reflections of J): `Auto` runs AVX2 with FMA on x86-64 CPUs that
  /// have both and the baseline code elsewhere; `Baseline` runs the x86-64 baseline (SSE2)
  /// code on every machine. FMA rounds differently, so only `Baseline` gives the same bits
  /// on every x86-64 machine; both satisfy the same KKT tolerance.
  enum class Kernels { Auto, Baseline };
  Kernels kernels = Kernels::Auto;
};

}  // namespace odilab::controller::qp
