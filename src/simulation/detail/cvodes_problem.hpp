// The one RAII owner of a CVODES problem of the continuous mode's 27-state
// closed loop (docs/model.md §5.1), shared by the simulator and the
// forward sensitivities (internal to formtune_simulation; needs the SUNDIALS
// headers): the context, the state and quadrature vectors with their
// fixed-size operations (fixed_size_ops.hpp), BDF with a dense Newton
// matrix and the fixed-size LU (fixed_dense_solver.hpp), the quadratures
// under error control, CVODES's error messages kept for the result (a
// library never prints), and the run's statistics over restarts. Its
// callbacks keep their exceptions in the problem's CallbackGuard
// (c_boundary.hpp), rethrown once CVODES has returned.
#pragma once

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <type_traits>

#include "formtune/models/errors.hpp"
#include "formtune/simulation/detail/c_boundary.hpp"
#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/simulation/detail/fixed_dense_solver.hpp"
#include "formtune/simulation/detail/fixed_size_ops.hpp"

namespace formtune::detail {

/// What CVODES hands every callback of a CvodesProblem (its user data): the
/// caller's object, given to init(), and the problem's guard.
struct CvodesUser {
  void* object = nullptr;
  CallbackGuard* guard = nullptr;
};

/// The body of a CVODES callback (right-hand side, quadrature, sensitivity)
/// on the caller's object of type T: f(T&) returns the callback's flag. An
/// exception is kept in the problem's guard and CVODES gets -1
/// (unrecoverable), so that it returns at once; the problem rethrows it.
template <class T, class F>
int cvodes_callback(void* user, F&& f) noexcept {
  const CvodesUser& u = *static_cast<const CvodesUser*>(user);
  return u.guard->guarded([&] { return f(*static_cast<T*>(u.object)); }, -1);
}

class CvodesProblem {
 public:
  /// The loop's `states` states (zero; kLoopStates for the triangle, 9 N for
  /// N robots) and `quadratures` integrals (zero).
  CvodesProblem(int states, int quadratures) : states_(states) {
    // Each resource is owned by its member as soon as it exists: a throw
    // below runs the destructors of the members, which free what was
    // allocated before it.
    SUNContext ctx = nullptr;
    check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
    ctx_.reset(ctx);
    y_.reset(N_VNew_Serial(states_, context()));
    yQ_.reset(N_VNew_Serial(quadratures, context()));
    // BDF with a dense Newton solver: the loop is stiff (measured: Adams with
    // fixed-point iteration takes 45x more steps on paper-exp1).
    mem_.reset(CVodeCreate(CV_BDF, context()));
    if (!y_ || !yQ_ || !mem_) throw RunFailure("CVODES: out of memory");
    // From the first call on: CVODES's default handler would print the
    // messages of CVodeInit and the settings (a library never prints).
    check(CVodeSetErrHandlerFn(memory(), &CvodesProblem::keep_message, this),
          "CVodeSetErrHandlerFn");
    // Fixed-size operations, bit for bit the serial ones; CVODES clones its
    // work vectors (and the sensitivities') from these and inherits them.
    use_fixed_size_vector_ops(y_vector());
    use_fixed_size_vector_ops(yQ_vector());
    N_VConst(0.0, y_vector());
    N_VConst(0.0, yQ_vector());
  }
  CvodesProblem(const CvodesProblem&) = delete;
  CvodesProblem& operator=(const CvodesProblem&) = delete;

  /// The state from y() at t = 0, the Newton solver, and the quadratures
  /// from yQ() with the same tolerances and under error control (the
  /// metrics are integrated by the same method, outside the Newton system).
  /// Every callback gets a CvodesUser whose object is `user`: they are
  /// written with cvodes_callback.
  void init(CVRhsFn f, CVQuadRhsFn fQ, void* user, double rtol, double atol) {
    user_.object = user;
    check(CVodeInit(memory(), f, 0.0, y_vector()), "CVodeInit");
    check(CVodeSStolerances(memory(), rtol, atol), "CVodeSStolerances");
    check(CVodeSetUserData(memory(), &user_), "CVodeSetUserData");
    check(CVodeSetMaxNumSteps(memory(), kMaxStepsPerCall), "CVodeSetMaxNumSteps");
    A_.reset(SUNDenseMatrix(states_, states_, context()));
    if (!A_) throw RunFailure("CVODES: out of memory");
    if (states_ == kFixedDenseSize) {
      use_fixed_size_matrix_ops(A_.get());  // and the saved Jacobian, its clone
      // The 27-state loop's Newton systems: a fixed-size LU, bit for bit
      // SUNLinSol_Dense's.
      LS_.reset(make_fixed_dense_solver(context()));
    } else {
      // N robots: SUNDIALS's dense LU on the 9 N states.
      LS_.reset(SUNLinSol_Dense(y_vector(), A_.get(), context()));
    }
    if (!LS_) throw RunFailure("CVODES: out of memory");
    check(CVodeSetLinearSolver(memory(), LS_.get(), A_.get()), "CVodeSetLinearSolver");
    check(CVodeQuadInit(memory(), fQ, yQ_vector()), "CVodeQuadInit");
    check(CVodeQuadSStolerances(memory(), rtol, atol), "CVodeQuadSStolerances");
    check(CVodeSetQuadErrCon(memory(), SUNTRUE), "CVodeSetQuadErrCon");
  }

  /// CVode toward tout (task CV_NORMAL or CV_ONE_STEP): its flag, or the
  /// exception a callback threw.
  int solve(double tout, double& t_reached, int task) {
    const int flag = CVode(memory(), tout, y_vector(), &t_reached, task);
    guard_.rethrow();
    return flag;
  }

  /// Restart at t from the current y and yQ (after a jump of the inputs),
  /// keeping the statistics of the finished segment.
  void restart(double t) {
    accumulate_stats();
    check(CVodeReInit(memory(), t, y_vector()), "CVodeReInit");
    check(CVodeQuadReInit(memory(), yQ_vector()), "CVodeQuadReInit");
    ++restarts_;
  }

  void set_stop_time(double t_stop) {
    check(CVodeSetStopTime(memory(), t_stop), "CVodeSetStopTime");
  }

  /// Steps taken since the last (re)start.
  long segment_steps() const {
    long nst = 0;
    CVodeGetNumSteps(mem_.get(), &nst);
    return nst;
  }
  double current_time() const {
    sunrealtype t = 0.0;
    CVodeGetCurrentTime(mem_.get(), &t);
    return t;
  }
  /// Adds the finished segment's steps and right-hand sides (the
  /// difference-quotient Jacobian's included) to the run's. First rethrows
  /// a callback's exception, for a caller that called CVode itself.
  void accumulate_stats() {
    guard_.rethrow();
    long nst = 0, nfe = 0, nfeLS = 0;
    CVodeGetNumSteps(memory(), &nst);
    CVodeGetNumRhsEvals(memory(), &nfe);
    CVodeGetNumLinRhsEvals(memory(), &nfeLS);
    steps_ += nst;
    rhs_ += nfe + nfeLS;
  }

  double* y() { return N_VGetArrayPointer(y_vector()); }
  double* yQ() { return N_VGetArrayPointer(yQ_vector()); }
  N_Vector y_vector() { return y_.get(); }
  N_Vector yQ_vector() { return yQ_.get(); }
  void* memory() { return mem_.get(); }
  SUNContext context() { return ctx_.get(); }
  int states() const { return states_; }
  const std::string& last_error() const { return last_error_; }
  /// Why a CVode call failed with `flag` when the loop itself saw nothing
  /// wrong (docs/model.md §5.4): "integrator failure (<flag name>: <CVODES's
  /// last message>)".
  std::string failure_reason(int flag) const {
    char* name = CVodeGetReturnFlagName(flag);
    std::string reason = std::string("integrator failure (") + (name ? name : "?") +
                         (last_error_.empty() ? "" : ": " + last_error_) + ")";
    std::free(name);
    return reason;
  }
  long steps() const { return steps_; }
  long rhs_evaluations() const { return rhs_; }
  long restarts() const { return restarts_; }

  /// Throws a callback's exception (the error handler's) if one was kept,
  /// else RunFailure if `flag` is a CVODES error.
  void check(int flag, const char* what) {
    guard_.rethrow();
    if (flag < 0) throw RunFailure(std::string("CVODES setup failed in ") + what);
  }

 private:
  // CVODES reports errors through this handler; keep the text for the
  // result's message instead of printing.
  static void keep_message(int, const char*, const char* function, char* msg, void* self) {
    auto& problem = *static_cast<CvodesProblem*>(self);
    problem.guard_.guarded([&] { problem.last_error_ = std::string(function) + ": " + msg; });
  }

  // The SUNDIALS objects' own free functions, for their unique_ptrs.
  struct Free {
    void operator()(SUNContext c) const noexcept { SUNContext_Free(&c); }
    void operator()(N_Vector v) const noexcept { N_VDestroy(v); }
    void operator()(SUNMatrix A) const noexcept { SUNMatDestroy(A); }
    void operator()(SUNLinearSolver S) const noexcept { SUNLinSolFree(S); }
  };
  struct FreeCvode {
    void operator()(void* mem) const noexcept { CVodeFree(&mem); }
  };
  template <class Handle>
  using Owned = std::unique_ptr<std::remove_pointer_t<Handle>, Free>;

  int states_;
  // Destroyed in reverse order: the CVODES memory first, the context last.
  Owned<SUNContext> ctx_;
  Owned<N_Vector> y_;
  Owned<N_Vector> yQ_;
  Owned<SUNMatrix> A_;
  Owned<SUNLinearSolver> LS_;
  std::unique_ptr<void, FreeCvode> mem_;
  CallbackGuard guard_;
  CvodesUser user_{nullptr, &guard_};
  std::string last_error_;
  long steps_ = 0, rhs_ = 0, restarts_ = 1;
};

}  // namespace formtune::detail
