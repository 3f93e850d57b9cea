// Nothing throws through NLopt (simulation/c_boundary.hpp): an exception
// raised inside the tuner's objective (a resumed history that does not
// match, an on_evaluation callback's error) reaches the caller as itself,
// same type and message, without unwinding through nlopt_optimize, and the
// optimizers of the stage are destroyed.
//
// Its own binary: it wraps NLopt's functions at link time (-Wl,--wrap, see
// CMakeLists.txt) to see an exception cross nlopt_optimize and to count the
// optimizers alive.
#include <gtest/gtest.h>
#include <nlopt.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "formtune/models/errors.hpp"
#include "formtune/tuning/gains/resume.hpp"
#include "formtune/tuning/gains/tuner.hpp"
#include "formtune/formats/tuning_yaml.hpp"
#include "fixtures/test_scenarios.hpp"

namespace {
int g_escaped_optimize = 0;  // exceptions that unwound through nlopt_optimize
int g_optimizers = 0;        // from nlopt_create, not yet destroyed
}  // namespace

extern "C" {
nlopt_opt __real_nlopt_create(nlopt_algorithm algorithm, unsigned n);
void __real_nlopt_destroy(nlopt_opt opt);
nlopt_result __real_nlopt_optimize(nlopt_opt opt, double* x, double* opt_f);

nlopt_opt __wrap_nlopt_create(nlopt_algorithm algorithm, unsigned n) {
  nlopt_opt opt = __real_nlopt_create(algorithm, n);
  if (opt) ++g_optimizers;
  return opt;
}
void __wrap_nlopt_destroy(nlopt_opt opt) {
  if (opt) --g_optimizers;
  __real_nlopt_destroy(opt);
}
nlopt_result __wrap_nlopt_optimize(nlopt_opt opt, double* x, double* opt_f) {
  try {
    return __real_nlopt_optimize(opt, x, opt_f);
  } catch (...) {
    ++g_escaped_optimize;
    throw;
  }
}
}

namespace formtune::tuning {
namespace {

using formtune::testing::analytic_scenario_yaml;
using formtune::testing::test_dir;
using formtune::testing::write_file;

/// Not one of formtune's: the caller must get this very type back.
struct CallbackError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class TunerBoundary : public ::testing::Test {
 protected:
  void SetUp() override {
    g_escaped_optimize = 0;
    optimizers_ = g_optimizers;
  }
  void TearDown() override { EXPECT_EQ(g_optimizers, optimizers_) << "an NLopt optimizer leaked"; }

  /// pd on a 2 s analytic scenario, k1 tuned by `algorithm`.
  static TuningProblem problem(const std::string& name, const std::string& algorithm) {
    const auto dir = test_dir("boundary_" + name);
    write_file(dir / "s.yaml", analytic_scenario_yaml(2.0));
    write_file(dir / "tuning.yaml",
               "scenarios: [s.yaml]\ncontroller: pd\n"
               "tune: {k1: {lower: 0.2, upper: 4, scale: log}}\n"
               "optimizer: {algorithm: " +
                   algorithm + ", max_evaluations: 20, threads: 1}\n");
    return load_tuning_file((dir / "tuning.yaml").string());
  }

  int optimizers_ = 0;  // alive before the test
};

TEST_F(TunerBoundary, AnOnEvaluationErrorReachesTheCallerAsItself) {
  // LN_AUGLAG runs a local optimizer inside: two optimizers to destroy.
  for (const std::string algorithm : {"LN_BOBYQA", "LN_AUGLAG"}) {
    SCOPED_TRACE(algorithm);
    g_escaped_optimize = 0;
    const TuningProblem p = problem(algorithm, algorithm);
    TuneOptions options;
    int seen = 0;
    options.on_evaluation = [&](const EvaluationRecord& record) {
      ++seen;
      // Evaluation 0 is the scenarios' own gains, outside NLopt; 2 is inside.
      if (record.index == 2) throw CallbackError("history disk full");
    };
    try {
      tune_cascade(p, p.cascades[0], 0, options);
      ADD_FAILURE() << "no exception";
    } catch (const CallbackError& e) {
      EXPECT_STREQ(e.what(), "history disk full");
    }
    EXPECT_EQ(seen, 3) << "evaluations recorded after the error";
    EXPECT_EQ(g_escaped_optimize, 0) << "the exception unwound through nlopt_optimize";
    EXPECT_EQ(g_optimizers, optimizers_) << "an NLopt optimizer leaked";
  }
}

TEST_F(TunerBoundary, AResumedHistoryThatDoesNotMatchIsAnInputErrorWithItsMessage) {
  const TuningProblem p = problem("resume", "LN_BOBYQA");
  // Evaluation 0 as the tuner records it, so that it replays exactly.
  std::vector<EvaluationRecord> records;
  std::vector<Evaluation> evaluations;
  TuneOptions record_all;
  record_all.on_evaluation = [&](const EvaluationRecord& r) {
    records.push_back(r);
    evaluations.push_back(*r.evaluation);
  };
  tune_cascade(p, p.cascades[0], 0, record_all);
  ASSERT_GE(records.size(), 2u);
  ASSERT_EQ(records[0].values.size(), 1);

  // Row 1, the first evaluation NLopt asks for, holds other gains.
  ResumeHistory history;
  history.path = "foreign.csv";
  history.columns = {records[0].variables->at(0).column};
  HistoryRow initial;
  initial.line = 3;
  initial.controller = records[0].controller;
  initial.index = 0;
  initial.algorithm = "initial";
  initial.columns = {records[0].values(0)};
  initial.cost = evaluations[0].cost;
  initial.ok = true;
  HistoryRow foreign = initial;
  foreign.line = 4;
  foreign.index = 1;
  foreign.stage = 1;
  foreign.algorithm = "LN_BOBYQA";
  foreign.columns = {records[1].values(0) * 1.5};
  history.cascades = {{initial, foreign}};
  history.rows = 2;

  TuneOptions resume;
  resume.resume = &history;
  try {
    tune_cascade(p, p.cascades[0], 0, resume);
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "foreign.csv:4: evaluation 1 of pd holds other gains than the optimizer asks for: "
              "not this problem's history");
  }
  EXPECT_EQ(g_escaped_optimize, 0) << "the exception unwound through nlopt_optimize";
}

}  // namespace
}  // namespace formtune::tuning
