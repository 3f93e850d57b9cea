// Nothing throws through SUNDIALS (simulation/c_boundary.hpp): an exception
// raised in a CVODES callback reaches the caller as itself once CVode has
// returned, without unwinding through CVode; a CVODES problem or linear
// solver that fails halfway through its construction frees what it had.
//
// Its own binary: it wraps SUNDIALS functions at link time (-Wl,--wrap, see
// CMakeLists.txt) to see an exception cross CVode, to make CVodeCreate fail
// and to count the contexts, vectors and linear solvers alive, and it
// makes an allocation inside a callback fail through the tests' one operator
// new (tests/allocation_counter.hpp; the right-hand sides allocate only to
// word a failure).
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <new>
#include <string>

#include "allocation_counter.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/simulation/detail/cvodes_problem.hpp"
#include "formtune/simulation/detail/fixed_dense_solver.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/sensitivity.hpp"
#include "formtune/simulation/simulator.hpp"

namespace {

std::atomic<bool>& g_fail_new = formtune::testing::g_fail_allocations;  // operator new throws
bool g_fail_new_in_cvode = false;                                       // ... while CVode runs
std::atomic<bool>* g_stop_in_cvode = nullptr;                           // raised as CVode starts
bool g_fail_cvode_create = false;
int g_escaped_cvode = 0;               // exceptions that unwound through CVode
int g_contexts = 0;                    // SUNContexts alive
int g_solvers = 0;                     // SUNLinearSolvers alive (SUNLinSolNewEmpty)
std::array<N_Vector, 64> g_vectors{};  // from N_VNew_Serial, not yet destroyed

int live_vectors() {
  int n = 0;
  for (N_Vector v : g_vectors) n += v != nullptr;
  return n;
}

}  // namespace

extern "C" {
int __real_CVode(void* mem, sunrealtype tout, N_Vector yout, sunrealtype* tret, int itask);
void* __real_CVodeCreate(int lmm, SUNContext ctx);
int __real_SUNContext_Create(void* comm, SUNContext* ctx);
int __real_SUNContext_Free(SUNContext* ctx);
N_Vector __real_N_VNew_Serial(sunindextype length, SUNContext ctx);
void __real_N_VDestroy(N_Vector v);
SUNLinearSolver __real_SUNLinSolNewEmpty(SUNContext ctx);
void __real_SUNLinSolFreeEmpty(SUNLinearSolver S);

int __wrap_CVode(void* mem, sunrealtype tout, N_Vector yout, sunrealtype* tret, int itask) {
  if (g_stop_in_cvode) g_stop_in_cvode->store(true);
  g_fail_new = g_fail_new_in_cvode;
  try {
    const int flag = __real_CVode(mem, tout, yout, tret, itask);
    g_fail_new = false;
    return flag;
  } catch (...) {
    g_fail_new = false;
    ++g_escaped_cvode;
    throw;
  }
}
void* __wrap_CVodeCreate(int lmm, SUNContext ctx) {
  return g_fail_cvode_create ? nullptr : __real_CVodeCreate(lmm, ctx);
}
int __wrap_SUNContext_Create(void* comm, SUNContext* ctx) {
  const int flag = __real_SUNContext_Create(comm, ctx);
  if (flag == 0) ++g_contexts;
  return flag;
}
int __wrap_SUNContext_Free(SUNContext* ctx) {
  if (ctx && *ctx) --g_contexts;
  return __real_SUNContext_Free(ctx);
}
N_Vector __wrap_N_VNew_Serial(sunindextype length, SUNContext ctx) {
  N_Vector v = __real_N_VNew_Serial(length, ctx);
  for (N_Vector& slot : g_vectors)
    if (!slot) {
      slot = v;
      break;
    }
  return v;
}
void __wrap_N_VDestroy(N_Vector v) {
  for (N_Vector& slot : g_vectors)
    if (v && slot == v) slot = nullptr;
  __real_N_VDestroy(v);
}
SUNLinearSolver __wrap_SUNLinSolNewEmpty(SUNContext ctx) {
  SUNLinearSolver S = __real_SUNLinSolNewEmpty(ctx);
  if (S) ++g_solvers;
  return S;
}
void __wrap_SUNLinSolFreeEmpty(SUNLinearSolver S) {
  if (S) --g_solvers;
  __real_SUNLinSolFreeEmpty(S);
}
}

namespace formtune {
namespace {

class CvodesBoundary : public ::testing::Test {
 protected:
  void SetUp() override {
    contexts_ = g_contexts;
    vectors_ = live_vectors();
    solvers_ = g_solvers;
    g_escaped_cvode = 0;
    g_fail_new_in_cvode = false;
    g_stop_in_cvode = nullptr;
    g_fail_cvode_create = false;
  }
  void TearDown() override {
    g_fail_new = false;
    g_fail_new_in_cvode = false;
    g_stop_in_cvode = nullptr;
    g_fail_cvode_create = false;
    // Whatever happened, the test left nothing of SUNDIALS behind.
    EXPECT_EQ(g_contexts, contexts_);
    EXPECT_EQ(live_vectors(), vectors_);
    EXPECT_EQ(g_solvers, solvers_);
  }

  /// paper-exp1 for one second, whose first right-hand side diverges: its
  /// commands exceed a tiny max_command, and wording that failure allocates.
  static Scenario diverging() {
    Scenario s = load_scenario("paper-exp1", "pd");
    s.simulation.duration_s = 1.0;
    s.simulation.max_command = 1e-6;
    return s;
  }

  int contexts_ = 0, vectors_ = 0, solvers_ = 0;  // alive before the test
};

TEST_F(CvodesBoundary, TheScenarioDivergesInTheFirstRightHandSide) {
  // What the tests below rely on: without an injected failure, the run
  // ends as diverged at t = 0.
  const SimulationResult r = simulate(diverging());
  EXPECT_EQ(r.status, SimulationStatus::kDiverged) << r.message;
  EXPECT_EQ(r.failure_time_s, 0.0);
}

TEST_F(CvodesBoundary, AnExceptionInTheRightHandSideReachesTheCallerAfterCVode) {
  g_fail_new_in_cvode = true;
  EXPECT_THROW(simulate(diverging()), std::bad_alloc);
  EXPECT_EQ(g_escaped_cvode, 0) << "the exception unwound through CVode";
}

TEST_F(CvodesBoundary, AnExceptionInTheSensitivityRightHandSideReachesTheCallerAfterCVode) {
  g_fail_new_in_cvode = true;
  EXPECT_THROW(simulate_sensitivities(diverging(), {{"k1", -1}}), std::bad_alloc);
  EXPECT_EQ(g_escaped_cvode, 0) << "the exception unwound through CVode";
}

TEST_F(CvodesBoundary, AnExceptionInTheErrorHandlerReachesTheCallerAfterCVode) {
  // The stop flag rises as CVode starts: the right-hand side fails without
  // allocating ("interrupted"), and CVODES's error handler, which keeps
  // CVODES's message in a std::string, is where the allocation fails.
  std::atomic<bool> stop{false};
  g_stop_in_cvode = &stop;
  g_fail_new_in_cvode = true;
  SimulateOptions options;
  options.stop = &stop;
  Scenario s = load_scenario("paper-exp1", "pd");
  s.simulation.duration_s = 1.0;
  EXPECT_THROW(simulate(s, options), std::bad_alloc);
  EXPECT_EQ(g_escaped_cvode, 0) << "the exception unwound through CVode";
}

TEST_F(CvodesBoundary, AProblemThatFailsHalfwayFreesWhatItHad) {
  // CVodeCreate fails after the context and both vectors exist.
  g_fail_cvode_create = true;
  try {
    detail::CvodesProblem problem(detail::kLoopStates, detail::kQuadratures);
    ADD_FAILURE() << "no exception";
  } catch (const RunFailure& e) {
    EXPECT_STREQ(e.what(), "CVODES: out of memory");
  }
  EXPECT_EQ(g_contexts, contexts_);
  EXPECT_EQ(live_vectors(), vectors_);
  // A complete one holds one context and two vectors, and frees them.
  g_fail_cvode_create = false;
  {
    detail::CvodesProblem problem(detail::kLoopStates, detail::kQuadratures);
    EXPECT_EQ(g_contexts, contexts_ + 1);
    EXPECT_EQ(live_vectors(), vectors_ + 2);
  }
}

TEST_F(CvodesBoundary, ALinearSolverWhoseContentCannotBeAllocatedLeavesNothing) {
  SUNContext ctx = nullptr;
  ASSERT_EQ(SUNContext_Create(nullptr, &ctx), 0);
  g_fail_new = true;
  EXPECT_THROW(detail::make_fixed_dense_solver(ctx), std::bad_alloc);
  g_fail_new = false;
  EXPECT_EQ(g_solvers, solvers_);
  SUNLinearSolver S = detail::make_fixed_dense_solver(ctx);
  EXPECT_EQ(g_solvers, solvers_ + 1);
  SUNLinSolFree(S);
  SUNContext_Free(&ctx);
}

}  // namespace
}  // namespace formtune
