// The one RAII owner of a CVODES problem of the continuous mode's 27-state
// closed loop (docs/model.md §5.1), shared by the simulator and the
// forward sensitivities (internal to formtune_simulation; needs the SUNDIALS
// headers): the context, the state and quadrature vectors with their
// fixed-size operations (fixed_size_ops.hpp), BDF with a dense Newton
// matrix and the fixed-size LU (fixed_dense_solver.hpp), the quadratures
// under error control, CVODES's error messages kept for the result (a
// library never prints), and the run's statistics over restarts.
#pragma once

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <string>

#include "formtune/models/errors.hpp"
#include "formtune/simulation/closed_loop.hpp"
#include "formtune/simulation/fixed_dense_solver.hpp"
#include "formtune/simulation/fixed_size_ops.hpp"

namespace formtune::detail {

class CvodesProblem {
 public:
  /// The loop's kLoopStates states (zero) and `quadratures` integrals (zero).
  explicit CvodesProblem(int quadratures) {
    check(SUNContext_Create(nullptr, &ctx_), "SUNContext_Create");
    y_ = N_VNew_Serial(kLoopStates, ctx_);
    yQ_ = N_VNew_Serial(quadratures, ctx_);
    // BDF with a dense Newton solver: the loop is stiff (measured: Adams with
    // fixed-point iteration takes 45x more steps on paper-exp1).
    mem_ = CVodeCreate(CV_BDF, ctx_);
    if (!y_ || !yQ_ || !mem_) throw RunFailure("CVODES: out of memory");
    // Fixed-size operations, bit for bit the serial ones; CVODES clones its
    // work vectors (and the sensitivities') from these and inherits them.
    use_fixed_size_vector_ops(y_);
    use_fixed_size_vector_ops(yQ_);
    N_VConst(0.0, y_);
    N_VConst(0.0, yQ_);
  }
  ~CvodesProblem() {
    if (mem_) CVodeFree(&mem_);
    if (LS_) SUNLinSolFree(LS_);
    if (A_) SUNMatDestroy(A_);
    if (yQ_) N_VDestroy(yQ_);
    if (y_) N_VDestroy(y_);
    if (ctx_) SUNContext_Free(&ctx_);
  }
  CvodesProblem(const CvodesProblem&) = delete;
  CvodesProblem& operator=(const CvodesProblem&) = delete;

  /// The state from y() at t = 0, the Newton solver, and the quadratures
  /// from yQ() with the same tolerances and under error control (the
  /// metrics are integrated by the same method, outside the Newton system).
  void init(CVRhsFn f, CVQuadRhsFn fQ, void* user, double rtol, double atol) {
    check(CVodeInit(mem_, f, 0.0, y_), "CVodeInit");
    check(CVodeSStolerances(mem_, rtol, atol), "CVodeSStolerances");
    check(CVodeSetUserData(mem_, user), "CVodeSetUserData");
    check(CVodeSetMaxNumSteps(mem_, kMaxStepsPerCall), "CVodeSetMaxNumSteps");
    check(CVodeSetErrHandlerFn(mem_, &CvodesProblem::keep_message, this), "CVodeSetErrHandlerFn");
    A_ = SUNDenseMatrix(kLoopStates, kLoopStates, ctx_);
    if (!A_) throw RunFailure("CVODES: out of memory");
    use_fixed_size_matrix_ops(A_);  // and the saved Jacobian, its clone
    // The 27-state loop's Newton systems: a fixed-size LU, bit for bit
    // SUNLinSol_Dense's.
    LS_ = make_fixed_dense_solver(ctx_);
    check(CVodeSetLinearSolver(mem_, LS_, A_), "CVodeSetLinearSolver");
    check(CVodeQuadInit(mem_, fQ, yQ_), "CVodeQuadInit");
    check(CVodeQuadSStolerances(mem_, rtol, atol), "CVodeQuadSStolerances");
    check(CVodeSetQuadErrCon(mem_, SUNTRUE), "CVodeSetQuadErrCon");
  }

  /// Restart at t from the current y and yQ (after a jump of the inputs),
  /// keeping the statistics of the finished segment.
  void restart(double t) {
    accumulate_stats();
    check(CVodeReInit(mem_, t, y_), "CVodeReInit");
    check(CVodeQuadReInit(mem_, yQ_), "CVodeQuadReInit");
    ++restarts_;
  }

  void set_stop_time(double t_stop) { check(CVodeSetStopTime(mem_, t_stop), "CVodeSetStopTime"); }
  void set_max_steps(long steps) { check(CVodeSetMaxNumSteps(mem_, steps), "CVodeSetMaxNumSteps"); }

  /// Steps taken since the last (re)start.
  long segment_steps() const {
    long nst = 0;
    CVodeGetNumSteps(mem_, &nst);
    return nst;
  }
  double current_time() const {
    sunrealtype t = 0.0;
    CVodeGetCurrentTime(mem_, &t);
    return t;
  }
  /// Adds the finished segment's steps and right-hand sides (the
  /// difference-quotient Jacobian's included) to the run's.
  void accumulate_stats() {
    long nst = 0, nfe = 0, nfeLS = 0;
    CVodeGetNumSteps(mem_, &nst);
    CVodeGetNumRhsEvals(mem_, &nfe);
    CVodeGetNumLinRhsEvals(mem_, &nfeLS);
    steps_ += nst;
    rhs_ += nfe + nfeLS;
  }

  double* y() { return N_VGetArrayPointer(y_); }
  double* yQ() { return N_VGetArrayPointer(yQ_); }
  N_Vector y_vector() { return y_; }
  N_Vector yQ_vector() { return yQ_; }
  void* memory() { return mem_; }
  SUNContext context() { return ctx_; }
  const std::string& last_error() const { return last_error_; }
  long steps() const { return steps_; }
  long rhs_evaluations() const { return rhs_; }
  long restarts() const { return restarts_; }

  static void check(int flag, const char* what) {
    if (flag < 0) throw RunFailure(std::string("CVODES setup failed in ") + what);
  }

 private:
  // CVODES reports errors through this handler; keep the text for the
  // result's message instead of printing.
  static void keep_message(int, const char*, const char* function, char* msg, void* self) {
    static_cast<CvodesProblem*>(self)->last_error_ = std::string(function) + ": " + msg;
  }

  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr;
  N_Vector yQ_ = nullptr;
  void* mem_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver LS_ = nullptr;
  std::string last_error_;
  long steps_ = 0, rhs_ = 0, restarts_ = 1;
};

}  // namespace formtune::detail
