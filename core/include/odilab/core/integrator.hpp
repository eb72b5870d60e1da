#pragma once

/// @file
/// Numerical integration of x' = f(t, x) with SUNDIALS (CVODE Adams, CVODE BDF, ARKODE ERK,
/// ARKODE DIRK).
///
/// This is the only place odilab links SUNDIALS: the static archives are linked into the
/// shared odilab_core library with their symbols hidden (see docs/design.md and
/// TOOLCHAIN.md, "Crash 2"), and no SUNDIALS type appears in this header.
///
/// Semantics, designed for zero-order-hold plants stepped tick by tick:
/// * `reset(t0, x0)` (re)starts the integration; call it whenever the right-hand side
///   changes discontinuously (a new held input). A restart drops CVODE to order 1; ARKODE DIRK
///   keeps its step size. Both implicit methods form a new Jacobian at the first step after it.
/// * `advance_to(t_stop)` integrates to exactly `t_stop` (the solver never steps past it),
///   or stops earlier at the first event, whose time and state are then reported.
/// * Counters accumulate over restarts.

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace odilab::core {

/// Integration method.
enum class IntegratorMethod {
  CvodeAdams,  ///< CVODE, variable-order Adams-Moulton with fixed-point iteration (non-stiff)
  CvodeBdf,    ///< CVODE, variable-order BDF with Newton iteration and dense direct solver (stiff)
  ArkodeErk,   ///< ARKODE ERKStep, adaptive explicit Runge-Kutta (default table, order 4); one-step
  /// ARKODE ARKStep, fully implicit: diagonally implicit Runge-Kutta (default table of order 4,
  /// SDIRK 5-stage), Newton iteration with the dense direct solver and difference-quotient
  /// Jacobian (stiff); one-step. Restarts keep its step size (ARKStepReset).
  ArkodeDirk,
};

/// "cvode-adams", "cvode-bdf", "arkode-erk" or "arkode-dirk".
std::string_view to_string(IntegratorMethod method);
/// Parses the names of to_string(); throws InvalidInput naming `parameter` otherwise.
IntegratorMethod parse_integrator_method(std::string_view text,
                                         const std::string& parameter = "integrator");

/// Tolerances and limits. The defaults suit trajectories of the saturated ODE.
struct IntegratorSettings {
  IntegratorMethod method = IntegratorMethod::CvodeAdams;
  double rtol = 1e-8;          ///< relative tolerance (> 0)
  double atol = 1e-10;         ///< absolute tolerance, every component (> 0)
  long max_steps = 1'000'000;  ///< internal steps allowed per advance_to() call (> 0)
  double max_step = 0.0;       ///< largest internal step [s]; 0: no limit
  double initial_step = 0.0;   ///< first internal step [s]; 0: the solver's estimate
};

/// Work counters, accumulated over every restart since construction.
struct IntegratorCounters {
  long steps = 0;      ///< accepted internal steps
  long rhs_evals = 0;  ///< right-hand-side evaluations (including those for Jacobians)
  /// Jacobians formed (by difference quotients, dim() right-hand sides each; implicit methods)
  long jacobian_evals = 0;
  long event_evals = 0;   ///< event-function evaluations
  long failed_steps = 0;  ///< error-test and convergence failures
  long restarts = 0;      ///< calls to reset() after the first
};

/// Right-hand side: writes f(t, x) into `xdot` (same size as x). Returns 0 on success,
/// a positive value for a recoverable failure (the solver retries with a smaller step),
/// a negative value for an unrecoverable one (advance_to() then reports Failure). ARKODE's
/// ERKStep and ARKStep (SUNDIALS 6.4) cannot recover from a positive code (ARKStep only inside
/// its Newton iteration): with ArkodeErk and ArkodeDirk it usually also ends in Failure. A
/// non-finite xdot counts as recoverable. An exception thrown here is caught at the C boundary and
/// rethrown by advance_to() once SUNDIALS has returned.
using RhsFunction = std::function<int(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                      Eigen::Ref<Eigen::VectorXd> xdot)>;

/// Event function g(t, x): an event is a zero crossing of g.
using EventFunction = std::function<double(double t, const Eigen::Ref<const Eigen::VectorXd>& x)>;

/// Which zero crossings of the event function count.
enum class EventDirection {
  Any,      ///< either sign change
  Rising,   ///< g goes from negative to positive (e.g. g = h', a minimum of h)
  Falling,  ///< g goes from positive to negative
};

/// How advance_to() ended.
enum class AdvanceStatus {
  ReachedStopTime,  ///< time() == t_stop
  Event,            ///< an event occurred at time() < t_stop (or == t_stop)
  Failure,          ///< the solver failed; message() says why, state() is the last good state
};

/// Integrator for x' = f(t, x) of fixed dimension (1 to a few hundred states).
///
/// Not copyable; movable. Not thread-safe: use one instance per thread.
class Integrator {
 public:
  /// `dim` >= 1; throws InvalidInput naming the field ("integrator.dim", "integrator.rtol",
  /// ..., "integrator.rhs" for an empty function) for bad arguments.
  Integrator(Eigen::Index dim, RhsFunction rhs, IntegratorSettings settings = {});
  ~Integrator();
  Integrator(Integrator&&) noexcept;
  Integrator& operator=(Integrator&&) noexcept;
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  /// Installs (or replaces) the event function; it takes effect at the next reset().
  void set_event(EventFunction g, EventDirection direction = EventDirection::Any);
  /// Removes the event function; takes effect at the next reset().
  void clear_event();

  /// Starts (or restarts) at time t0 from x0 (size dim()). Throws InvalidInput
  /// ("integrator.x0", "integrator.t0") on a size mismatch or a non-finite value.
  void reset(double t0, const Eigen::Ref<const Eigen::VectorXd>& x0);

  /// Integrates from time() to exactly t_stop (t_stop >= time()), or to the first event
  /// in between. After an Event, calling advance_to() again continues past it.
  /// Requires a prior reset() (std::logic_error otherwise); throws InvalidInput naming
  /// "integrator.t_stop" for a non-finite t_stop or one before time(), and rethrows an
  /// exception from the right-hand side or event function. After Failure, time() and state()
  /// are where the call started: reset() before going on. Does not allocate after the first
  /// call.
  AdvanceStatus advance_to(double t_stop);

  /// Current time [s] (the stop time, the event time, or the last good time).
  double time() const;
  /// Current state (size dim()).
  const Eigen::VectorXd& state() const;
  /// Dimension of the state.
  Eigen::Index dim() const;
  /// Counters accumulated since construction.
  const IntegratorCounters& counters() const;
  const IntegratorSettings& settings() const;
  /// Why the last advance_to() failed (empty otherwise).
  const std::string& message() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace odilab::core
