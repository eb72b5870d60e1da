/// @file
/// SUNDIALS behind odilab::core::Integrator (CVODE Adams, CVODE BDF, ARKODE ERKStep, ARKODE
/// ARKStep as a fully implicit DIRK method).
///
/// Ownership: every SUNDIALS object (context, vector, matrix, linear and nonlinear solver,
/// solver memory) is held by a unique_ptr with its SUNDIALS destructor, declared in the order
/// that frees the solver memory first and the context last, so no early return or exception
/// leaks.
///
/// Callbacks: the C callbacks map the N_Vector data with Eigen::Map (no allocation) and call
/// the user's functions. A C++ exception thrown by the right-hand side or the event function
/// never crosses into SUNDIALS: the callback stores it and returns a fatal code, and
/// advance_to() rethrows it once the SUNDIALS call has returned (time() and state() are then
/// the last good point, message() names the exception). A right-hand side that returns
/// non-finite values is reported to the solver as a recoverable failure, so that it retries
/// with a smaller step; if that does not help, advance_to() reports Failure. ERKStep and ARKStep
/// in SUNDIALS 6.4 cannot recover from a recoverable failure (positive code; ARKStep only inside
/// its Newton iteration): with arkode-erk and arkode-dirk it ends advance_to() with Failure, like
/// a negative code.
///
/// Errors: SUNDIALS' error printing goes to a handler that stores the message instead of
/// writing to stderr; a failure of advance_to() reports it in message(). Setup calls that fail
/// (out of memory) throw std::runtime_error with that message.
///
/// Restarts: the first reset() creates the solver memory; later ones call CVodeReInit or
/// ERKStepReInit, which zero SUNDIALS' counters, so the counters seen so far are folded into
/// `base` first. ARKStep (DIRK) restarts with ARKStepReset, which keeps its counters and its step
/// size; its linear solver still forms a new Jacobian at the first step after it (one per restart
/// measured), as CVODE's does after CVodeReInit.
///
/// Jacobians (CVODE BDF, ARKODE DIRK): no Jacobian function is given, so SUNDIALS forms the dense
/// Jacobian by difference quotients, one right-hand side per state (counted in rhs_evals).

#include "odilab/core/integrator.hpp"

#include "odilab/core/error.hpp"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <fmt/format.h>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace odilab::core {

namespace {

struct ContextFree {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorFree {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixFree {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct LinearSolverFree {
  void operator()(SUNLinearSolver ls) const { SUNLinSolFree(ls); }
};
struct NonlinearSolverFree {
  void operator()(SUNNonlinearSolver nls) const { SUNNonlinSolFree(nls); }
};
/// Which SUNDIALS package owns a solver memory.
enum class Package { kCvode, kErkStep, kArkStep };

Package package_of(IntegratorMethod method) {
  switch (method) {
    case IntegratorMethod::CvodeAdams:
    case IntegratorMethod::CvodeBdf:
      break;
    case IntegratorMethod::ArkodeErk:
      return Package::kErkStep;
    case IntegratorMethod::ArkodeDirk:
      return Package::kArkStep;
  }
  return Package::kCvode;
}

struct SolverMemoryFree {
  Package package = Package::kCvode;
  void operator()(void* mem) const {
    switch (package) {
      case Package::kCvode:
        CVodeFree(&mem);
        break;
      case Package::kErkStep:
        ERKStepFree(&mem);
        break;
      case Package::kArkStep:
        ARKStepFree(&mem);
        break;
    }
  }
};

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextFree>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorFree>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixFree>;
using LinearSolverPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverFree>;
using NonlinearSolverPtr =
    std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinearSolverFree>;
using SolverMemoryPtr = std::unique_ptr<void, SolverMemoryFree>;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
/// Relative change of gamma that triggers a new Newton matrix in ARKStep (see create_solver).
constexpr double kDirkDeltaGammaMax = 0.01;
constexpr const char* kMethodNames = "cvode-adams, cvode-bdf, arkode-erk or arkode-dirk";
constexpr std::array kAllMethods = {IntegratorMethod::CvodeAdams, IntegratorMethod::CvodeBdf,
                                    IntegratorMethod::ArkodeErk, IntegratorMethod::ArkodeDirk};

void validate(Eigen::Index dim, const RhsFunction& rhs, const IntegratorSettings& s) {
  if (dim < 1) {
    throw InvalidInput("integrator.dim", std::to_string(dim), "integrator.dim >= 1");
  }
  if (!rhs) {
    throw InvalidInput("integrator.rhs", "an empty function", "a callable right-hand side");
  }
  switch (s.method) {
    case IntegratorMethod::CvodeAdams:
    case IntegratorMethod::CvodeBdf:
    case IntegratorMethod::ArkodeErk:
    case IntegratorMethod::ArkodeDirk:
      break;
    default:
      throw InvalidInput("integrator.method", std::to_string(static_cast<int>(s.method)),
                         kMethodNames);
  }
  require_positive("integrator.rtol", s.rtol);
  require_positive("integrator.atol", s.atol);
  if (s.max_steps <= 0) {
    throw InvalidInput("integrator.max_steps", std::to_string(s.max_steps),
                       "integrator.max_steps > 0");
  }
  require_in_range("integrator.max_step", s.max_step, 0.0, kInfinity,
                   "integrator.max_step >= 0 (0: no limit)");
  require_in_range("integrator.initial_step", s.initial_step, 0.0, kInfinity,
                   "integrator.initial_step >= 0 (0: estimated by the solver)");
}

/// The what() of a stored exception, for message().
std::string describe(const std::exception_ptr& exception) {
  try {
    std::rethrow_exception(exception);
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an exception not derived from std::exception";
  }
}

}  // namespace

std::string_view to_string(IntegratorMethod method) {
  switch (method) {
    case IntegratorMethod::CvodeAdams:
      return "cvode-adams";
    case IntegratorMethod::CvodeBdf:
      return "cvode-bdf";
    case IntegratorMethod::ArkodeErk:
      return "arkode-erk";
    case IntegratorMethod::ArkodeDirk:
      return "arkode-dirk";
  }
  return "unknown";
}

IntegratorMethod parse_integrator_method(std::string_view text, const std::string& parameter) {
  for (const auto method : kAllMethods) {
    if (text == to_string(method)) {
      return method;
    }
  }
  throw InvalidInput(parameter, std::string(text), kMethodNames);
}

struct Integrator::Impl {
  Impl(Eigen::Index n, RhsFunction f, const IntegratorSettings& s);

  Package package() const { return package_of(settings.method); }
  Eigen::Map<Eigen::VectorXd> y_map() { return {N_VGetArrayPointer(y.get()), dim}; }

  /// Throws std::runtime_error unless a call that fails only on misuse or out of memory (setup,
  /// getters) returned 0.
  void check(int flag, const char* call) const;
  void create_solver(double t0);
  void restart_solver(double t0);
  void install_event();
  /// Counters = base + SUNDIALS' counters of the current run (since the last (Re)Init).
  void update_counters();
  /// Reports a failure of the solver call that returned `flag` at `t_failed`.
  AdvanceStatus fail(int flag, double t_failed);

  static int rhs_callback(sunrealtype t, N_Vector x, N_Vector xdot, void* user_data);
  static int event_callback(sunrealtype t, N_Vector x, sunrealtype* g, void* user_data);
  static void error_callback(int code, const char* module, const char* function, char* msg,
                             void* user_data);

  Eigen::Index dim;
  RhsFunction rhs;
  IntegratorSettings settings;
  EventFunction event;
  EventDirection direction = EventDirection::Any;
  bool event_changed = false;  ///< set_event() or clear_event() since the last reset()
  bool event_active = false;   ///< the solver has a root function installed

  double t = 0.0;
  Eigen::VectorXd state;
  IntegratorCounters counters;
  IntegratorCounters base;  ///< counters accumulated before the current solver run
  std::string message;
  std::string solver_message;  ///< last error reported by SUNDIALS' error handler
  std::exception_ptr pending;  ///< exception caught in a callback, rethrown later
  bool rhs_nonfinite = false;  ///< the right-hand side produced NaN or infinity
  int rhs_fatal_code = 0;      ///< negative code of the right-hand side, 0 if none

  // Declaration order = reverse destruction order: the solver memory goes first.
  ContextPtr context;
  VectorPtr y;  ///< initial value for (Re)Init, then the solver's output
  MatrixPtr matrix;
  LinearSolverPtr linear_solver;
  NonlinearSolverPtr nonlinear_solver;
  SolverMemoryPtr memory;
};

Integrator::Impl::Impl(Eigen::Index n, RhsFunction f, const IntegratorSettings& s)
    : dim(n), rhs(std::move(f)), settings(s), state(Eigen::VectorXd::Zero(n)) {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0 || ctx == nullptr) {
    throw std::runtime_error("odilab::core::Integrator: SUNContext_Create failed");
  }
  context.reset(ctx);
  const auto size = static_cast<sunindextype>(n);
  y.reset(N_VNew_Serial(size, ctx));
  if (!y) {
    throw std::runtime_error("odilab::core::Integrator: N_VNew_Serial failed");
  }
  if (settings.method == IntegratorMethod::CvodeBdf ||
      settings.method == IntegratorMethod::ArkodeDirk) {
    matrix.reset(SUNDenseMatrix(size, size, ctx));
    if (!matrix) {
      throw std::runtime_error("odilab::core::Integrator: SUNDenseMatrix failed");
    }
    linear_solver.reset(SUNLinSol_Dense(y.get(), matrix.get(), ctx));
    if (!linear_solver) {
      throw std::runtime_error("odilab::core::Integrator: SUNLinSol_Dense failed");
    }
  } else if (settings.method == IntegratorMethod::CvodeAdams) {
    // No Anderson acceleration (m = 0): plain fixed-point iteration, the classical choice
    // for non-stiff Adams-Moulton.
    nonlinear_solver.reset(SUNNonlinSol_FixedPoint(y.get(), 0, ctx));
    if (!nonlinear_solver) {
      throw std::runtime_error("odilab::core::Integrator: SUNNonlinSol_FixedPoint failed");
    }
  }
}

void Integrator::Impl::check(int flag, const char* call) const {
  if (flag != 0) {
    throw std::runtime_error(fmt::format("odilab::core::Integrator: {} failed (code {}): {}", call,
                                         flag, solver_message));
  }
}

void Integrator::Impl::create_solver(double t0) {
  if (package() == Package::kCvode) {
    const int lmm = settings.method == IntegratorMethod::CvodeBdf ? CV_BDF : CV_ADAMS;
    memory = SolverMemoryPtr(CVodeCreate(lmm, context.get()), SolverMemoryFree{Package::kCvode});
    if (!memory) {
      throw std::runtime_error("odilab::core::Integrator: CVodeCreate failed");
    }
    void* mem = memory.get();
    // The handler goes first so that errors of the calls below are captured too.
    check(CVodeSetErrHandlerFn(mem, &Impl::error_callback, this), "CVodeSetErrHandlerFn");
    check(CVodeInit(mem, &Impl::rhs_callback, t0, y.get()), "CVodeInit");
    check(CVodeSetUserData(mem, this), "CVodeSetUserData");
    check(CVodeSStolerances(mem, settings.rtol, settings.atol), "CVodeSStolerances");
    check(CVodeSetMaxNumSteps(mem, settings.max_steps), "CVodeSetMaxNumSteps");
    check(CVodeSetMaxStep(mem, settings.max_step), "CVodeSetMaxStep");
    check(CVodeSetInitStep(mem, settings.initial_step), "CVodeSetInitStep");
    if (linear_solver) {
      // No Jacobian function: CVODE's difference quotients (their rhs calls are counted).
      check(CVodeSetLinearSolver(mem, linear_solver.get(), matrix.get()), "CVodeSetLinearSolver");
    }
    if (nonlinear_solver) {
      check(CVodeSetNonlinearSolver(mem, nonlinear_solver.get()), "CVodeSetNonlinearSolver");
    }
  } else if (package() == Package::kArkStep) {
    // Fully implicit: no explicit part (fe = nullptr), f is the implicit part fi.
    memory =
        SolverMemoryPtr(ARKStepCreate(nullptr, &Impl::rhs_callback, t0, y.get(), context.get()),
                        SolverMemoryFree{Package::kArkStep});
    if (!memory) {
      throw std::runtime_error("odilab::core::Integrator: ARKStepCreate failed");
    }
    void* mem = memory.get();
    check(ARKStepSetErrHandlerFn(mem, &Impl::error_callback, this), "ARKStepSetErrHandlerFn");
    check(ARKStepSetUserData(mem, this), "ARKStepSetUserData");
    // Order 4: ARKODE's default DIRK table of that order (SDIRK 5-stage, L-stable).
    check(ARKStepSetOrder(mem, 4), "ARKStepSetOrder");
    check(ARKStepSStolerances(mem, settings.rtol, settings.atol), "ARKStepSStolerances");
    check(ARKStepSetMaxNumSteps(mem, settings.max_steps), "ARKStepSetMaxNumSteps");
    check(ARKStepSetMaxStep(mem, settings.max_step), "ARKStepSetMaxStep");
    check(ARKStepSetInitStep(mem, settings.initial_step), "ARKStepSetInitStep");
    // Newton (ARKStep's default nonlinear solver) with the dense direct solver; no Jacobian
    // function: difference quotients.
    check(ARKStepSetLinearSolver(mem, linear_solver.get(), matrix.get()), "ARKStepSetLinearSolver");
    // Rebuild the Newton matrix I - gamma J (from the saved Jacobian: no new difference
    // quotients) once gamma = h a_ii has changed by 1 %, not ARKODE's default 20 %. With 20 %, a
    // step cut short by a stop time was accepted with a Newton iterate far from converged: an
    // oscillator x'' = -4 x stopped every 0.25 s for 10 s at rtol 1e-8 ended 1.6e-4 off the closed
    // form (15 % of the nonlinear iterations failed); with 1 % it is 3.3e-9, with as many setups.
    check(ARKStepSetDeltaGammaMax(mem, kDirkDeltaGammaMax), "ARKStepSetDeltaGammaMax");
    // Each stage's Newton iteration starts from the interpolant of the last step extrapolated to
    // the stage time (ARKODE's "maximum order" predictor), not from y_n (its default): on 150
    // damped oscillators at rtol 1e-10 over 3 s the default left an error of 1.5e-7 with 4
    // convergence failures, this one 1e-11 with none and 4 % fewer right-hand sides. After a
    // restart (no interpolant yet) ARKODE uses y_n.
    check(ARKStepSetPredictorMethod(mem, 1), "ARKStepSetPredictorMethod");
  } else {
    memory = SolverMemoryPtr(ERKStepCreate(&Impl::rhs_callback, t0, y.get(), context.get()),
                             SolverMemoryFree{Package::kErkStep});
    if (!memory) {
      throw std::runtime_error("odilab::core::Integrator: ERKStepCreate failed");
    }
    void* mem = memory.get();
    check(ERKStepSetErrHandlerFn(mem, &Impl::error_callback, this), "ERKStepSetErrHandlerFn");
    check(ERKStepSetUserData(mem, this), "ERKStepSetUserData");
    check(ERKStepSetOrder(mem, 4), "ERKStepSetOrder");
    check(ERKStepSStolerances(mem, settings.rtol, settings.atol), "ERKStepSStolerances");
    check(ERKStepSetMaxNumSteps(mem, settings.max_steps), "ERKStepSetMaxNumSteps");
    check(ERKStepSetMaxStep(mem, settings.max_step), "ERKStepSetMaxStep");
    check(ERKStepSetInitStep(mem, settings.initial_step), "ERKStepSetInitStep");
  }
}

void Integrator::Impl::restart_solver(double t0) {
  update_counters();
  switch (package()) {
    case Package::kCvode:
      base = counters;
      check(CVodeReInit(memory.get(), t0, y.get()), "CVodeReInit");
      break;
    case Package::kErkStep:
      base = counters;
      check(ERKStepReInit(memory.get(), &Impl::rhs_callback, t0, y.get()), "ERKStepReInit");
      break;
    case Package::kArkStep:
      // ARKStepReset keeps SUNDIALS' counters: nothing to fold.
      check(ARKStepReset(memory.get(), t0, y.get()), "ARKStepReset");
      break;
  }
  ++base.restarts;
  counters.restarts = base.restarts;
}

void Integrator::Impl::install_event() {
  event_changed = false;
  if (!event && !event_active) {
    return;
  }
  void* mem = memory.get();
  const int count = event ? 1 : 0;
  auto* g = event ? &Impl::event_callback : nullptr;
  switch (package()) {
    case Package::kCvode:
      check(CVodeRootInit(mem, count, g), "CVodeRootInit");
      break;
    case Package::kErkStep:
      check(ERKStepRootInit(mem, count, g), "ERKStepRootInit");
      break;
    case Package::kArkStep:
      check(ARKStepRootInit(mem, count, g), "ARKStepRootInit");
      break;
  }
  if (event) {
    // SUNDIALS' convention: +1 counts only increasing g, -1 only decreasing g, 0 both.
    int rootdir = direction == EventDirection::Rising    ? 1
                  : direction == EventDirection::Falling ? -1
                                                         : 0;
    // An event function that is zero at the start is expected (reset on a contact).
    switch (package()) {
      case Package::kCvode:
        check(CVodeSetRootDirection(mem, &rootdir), "CVodeSetRootDirection");
        check(CVodeSetNoInactiveRootWarn(mem), "CVodeSetNoInactiveRootWarn");
        break;
      case Package::kErkStep:
        check(ERKStepSetRootDirection(mem, &rootdir), "ERKStepSetRootDirection");
        check(ERKStepSetNoInactiveRootWarn(mem), "ERKStepSetNoInactiveRootWarn");
        break;
      case Package::kArkStep:
        check(ARKStepSetRootDirection(mem, &rootdir), "ARKStepSetRootDirection");
        check(ARKStepSetNoInactiveRootWarn(mem), "ARKStepSetNoInactiveRootWarn");
        break;
    }
  }
  event_active = static_cast<bool>(event);
}

void Integrator::Impl::update_counters() {
  void* mem = memory.get();
  long steps = 0;
  long rhs_evals = 0;
  long jacobian_rhs_evals = 0;
  long jacobian_evals = 0;
  long event_evals = 0;
  long error_fails = 0;
  long convergence_fails = 0;
  int flags = 0;  // bitwise OR of the getters' codes: nonzero iff one failed
  if (package() == Package::kCvode) {
    flags |= CVodeGetNumSteps(mem, &steps);
    flags |= CVodeGetNumRhsEvals(mem, &rhs_evals);
    if (linear_solver) {
      flags |= CVodeGetNumLinRhsEvals(mem, &jacobian_rhs_evals);
      flags |= CVodeGetNumJacEvals(mem, &jacobian_evals);
    }
    if (event_active) {
      flags |= CVodeGetNumGEvals(mem, &event_evals);
    }
    flags |= CVodeGetNumErrTestFails(mem, &error_fails);
    flags |= CVodeGetNumNonlinSolvConvFails(mem, &convergence_fails);
  } else if (package() == Package::kArkStep) {
    long explicit_rhs_evals = 0;  // always 0: no explicit part
    flags |= ARKStepGetNumSteps(mem, &steps);
    flags |= ARKStepGetNumRhsEvals(mem, &explicit_rhs_evals, &rhs_evals);
    flags |= ARKStepGetNumLinRhsEvals(mem, &jacobian_rhs_evals);
    flags |= ARKStepGetNumJacEvals(mem, &jacobian_evals);
    if (event_active) {
      flags |= ARKStepGetNumGEvals(mem, &event_evals);
    }
    flags |= ARKStepGetNumErrTestFails(mem, &error_fails);
    flags |= ARKStepGetNumNonlinSolvConvFails(mem, &convergence_fails);
  } else {
    flags |= ERKStepGetNumSteps(mem, &steps);
    flags |= ERKStepGetNumRhsEvals(mem, &rhs_evals);
    // Without a root function ERKStep's count of g evaluations is not meaningful.
    if (event_active) {
      flags |= ERKStepGetNumGEvals(mem, &event_evals);
    }
    flags |= ERKStepGetNumErrTestFails(mem, &error_fails);
  }
  check(flags, "reading the solver's counters");
  counters.steps = base.steps + steps;
  counters.rhs_evals = base.rhs_evals + rhs_evals + jacobian_rhs_evals;
  counters.jacobian_evals = base.jacobian_evals + jacobian_evals;
  counters.event_evals = base.event_evals + event_evals;
  counters.failed_steps = base.failed_steps + error_fails + convergence_fails;
  counters.restarts = base.restarts;
}

AdvanceStatus Integrator::Impl::fail(int flag, double t_failed) {
  // time() and state() stay at the last point returned to the caller: the point SUNDIALS
  // returns on a failure is not consistent across methods (ERKStep returns the time of the
  // failed stage with the state of the last step).
  message = fmt::format("{} failed at t = {} s (code {}): {}", to_string(settings.method), t_failed,
                        flag, solver_message);
  if (rhs_fatal_code != 0) {
    message += fmt::format(" (the right-hand side returned {})", rhs_fatal_code);
  } else if (rhs_nonfinite) {
    message += " (the right-hand side returned non-finite values)";
  }
  return AdvanceStatus::Failure;
}

int Integrator::Impl::rhs_callback(sunrealtype t, N_Vector x, N_Vector xdot, void* user_data) {
  auto& self = *static_cast<Impl*>(user_data);
  // CVODE's fixed-point iteration (Adams) treats a fatal code like a convergence failure and
  // retries with ever smaller steps; repeating the code makes every retry fail, so the solver
  // gives up after its few allowed convergence failures instead of crawling towards t.
  if (self.rhs_fatal_code != 0) {
    return self.rhs_fatal_code;
  }
  if (self.pending) {
    return -1;
  }
  const Eigen::Map<const Eigen::VectorXd> x_map(N_VGetArrayPointer(x), self.dim);
  Eigen::Map<Eigen::VectorXd> xdot_map(N_VGetArrayPointer(xdot), self.dim);
  try {
    const int code = self.rhs(t, x_map, xdot_map);
    if (code == 0 && !xdot_map.allFinite()) {
      self.rhs_nonfinite = true;
      return 1;
    }
    if (code < 0) {
      self.rhs_fatal_code = code;
    }
    return code;
  } catch (...) {
    self.pending = std::current_exception();
    return -1;
  }
}

int Integrator::Impl::event_callback(sunrealtype t, N_Vector x, sunrealtype* g, void* user_data) {
  auto& self = *static_cast<Impl*>(user_data);
  const Eigen::Map<const Eigen::VectorXd> x_map(N_VGetArrayPointer(x), self.dim);
  try {
    g[0] = self.event(t, x_map);
    return std::isfinite(g[0]) ? 0 : -1;
  } catch (...) {
    self.pending = std::current_exception();
    return -1;
  }
}

void Integrator::Impl::error_callback(int code, const char* /*module*/, const char* function,
                                      char* msg, void* user_data) {
  // Warnings (code > 0, e.g. "t + h = t") are not failures; only errors are kept.
  if (code < 0) {
    static_cast<Impl*>(user_data)->solver_message = fmt::format("{}: {}", function, msg);
  }
}

Integrator::Integrator(Eigen::Index dim, RhsFunction rhs, IntegratorSettings settings) {
  validate(dim, rhs, settings);
  impl_ = std::make_unique<Impl>(dim, std::move(rhs), settings);
}

Integrator::~Integrator() = default;
Integrator::Integrator(Integrator&&) noexcept = default;
Integrator& Integrator::operator=(Integrator&&) noexcept = default;

void Integrator::set_event(EventFunction g, EventDirection direction) {
  impl_->event = std::move(g);
  impl_->direction = direction;
  impl_->event_changed = true;
}

void Integrator::clear_event() {
  impl_->event = nullptr;
  impl_->event_changed = true;
}

void Integrator::reset(double t0, const Eigen::Ref<const Eigen::VectorXd>& x0) {
  Impl& s = *impl_;
  require_finite("integrator.t0", t0);
  if (x0.size() != s.dim) {
    throw InvalidInput("integrator.x0", fmt::format("a vector of size {}", x0.size()),
                       fmt::format("size {} (the integrator's dimension)", s.dim));
  }
  for (Eigen::Index i = 0; i < x0.size(); ++i) {
    if (!std::isfinite(x0[i])) {
      require_finite(fmt::format("integrator.x0[{}]", i), x0[i]);
    }
  }
  s.y_map() = x0;
  if (!s.memory) {
    s.create_solver(t0);
    s.install_event();
  } else {
    s.restart_solver(t0);
    if (s.event_changed) {
      s.install_event();
    }
  }
  s.t = t0;
  s.state = x0;
  s.message.clear();
}

AdvanceStatus Integrator::advance_to(double t_stop) {
  Impl& s = *impl_;
  if (!s.memory) {
    throw std::logic_error("odilab::core::Integrator::advance_to() called before reset()");
  }
  if (!(std::isfinite(t_stop) && t_stop >= s.t)) {
    throw InvalidInput("integrator.t_stop", format_number(t_stop),
                       fmt::format("a finite t_stop >= time() = {}", format_number(s.t)));
  }
  s.message.clear();
  s.solver_message.clear();
  s.rhs_nonfinite = false;
  s.rhs_fatal_code = 0;
  if (t_stop == s.t) {
    return AdvanceStatus::ReachedStopTime;
  }

  void* mem = s.memory.get();
  sunrealtype t_reached = s.t;
  int flag = 0;
  // After an event the solver may already stand beyond t_stop (it interpolated back to the
  // event); it then interpolates to t_stop without stepping, and its stop time, which it has
  // not passed, must not be moved behind it (SUNDIALS rejects that).
  sunrealtype t_solver = s.t;
  if (s.package() == Package::kCvode) {
    flag = CVodeGetCurrentTime(mem, &t_solver);
    if (flag == CV_SUCCESS && t_stop > t_solver) {
      flag = CVodeSetStopTime(mem, t_stop);
    }
    if (flag == CV_SUCCESS) {
      flag = CVode(mem, t_stop, s.y.get(), &t_reached, CV_NORMAL);
    }
  } else if (s.package() == Package::kArkStep) {
    flag = ARKStepGetCurrentTime(mem, &t_solver);
    if (flag == ARK_SUCCESS && t_stop > t_solver) {
      flag = ARKStepSetStopTime(mem, t_stop);
    }
    if (flag == ARK_SUCCESS) {
      flag = ARKStepEvolve(mem, t_stop, s.y.get(), &t_reached, ARK_NORMAL);
    }
  } else {
    flag = ERKStepGetCurrentTime(mem, &t_solver);
    if (flag == ARK_SUCCESS && t_stop > t_solver) {
      flag = ERKStepSetStopTime(mem, t_stop);
    }
    if (flag == ARK_SUCCESS) {
      flag = ERKStepEvolve(mem, t_stop, s.y.get(), &t_reached, ARK_NORMAL);
    }
  }
  s.update_counters();

  if (s.pending) {
    std::exception_ptr pending = std::exchange(s.pending, nullptr);
    s.fail(flag, t_reached);
    s.message += "; a callback threw: " + describe(pending);
    std::rethrow_exception(pending);
  }
  // The successful codes of CVODE and ARKODE coincide.
  static_assert(CV_SUCCESS == ARK_SUCCESS && CV_TSTOP_RETURN == ARK_TSTOP_RETURN &&
                CV_ROOT_RETURN == ARK_ROOT_RETURN);
  const bool event = flag == CV_ROOT_RETURN;
  if (flag != CV_SUCCESS && flag != CV_TSTOP_RETURN && !event) {
    return s.fail(flag, t_reached);
  }
  auto x = s.y_map();
  if (!x.allFinite()) {
    s.solver_message = "the state became non-finite";
    return s.fail(flag, t_reached);
  }
  s.state = x;
  // The solver returns exactly t_stop when it stops there; assigning it makes time() == t_stop
  // a guarantee rather than an observation.
  s.t = event ? t_reached : t_stop;
  return event ? AdvanceStatus::Event : AdvanceStatus::ReachedStopTime;
}

double Integrator::time() const {
  return impl_->t;
}
const Eigen::VectorXd& Integrator::state() const {
  return impl_->state;
}
Eigen::Index Integrator::dim() const {
  return impl_->dim;
}
const IntegratorCounters& Integrator::counters() const {
  return impl_->counters;
}
const IntegratorSettings& Integrator::settings() const {
  return impl_->settings;
}
const std::string& Integrator::message() const {
  return impl_->message;
}

}  // namespace odilab::core
