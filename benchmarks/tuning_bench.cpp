// The cost of one tuning evaluation: pd-smcv at the paper's gains
// on paper-exp1 + paper-exp2, and a robust one over 16 plant samples of
// paper-exp1 at 1 and 2 threads (the scenarios × samples run in parallel).
#include <benchmark/benchmark.h>

#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/tuning/gains/cost.hpp"
#include "formtune/tuning/gains/tuner.hpp"

namespace {

using namespace formtune;
using namespace formtune::tuning;

TuningProblem paper_problem(std::initializer_list<const char*> presets, int threads) {
  TuningProblem p;
  for (const char* name : presets) p.scenarios.push_back({name, load_scenario(name), 1.0});
  p.cascades = {*parse_cascade_name("pd-smcv")};
  TunedGain k1{"k1", false, Scale::kLog, Eigen::VectorXd::Constant(1, 0.1),
               Eigen::VectorXd::Constant(1, 20.0)};
  p.tune = {k1};
  p.optimizer.threads = threads;
  return p;
}

void BM_TuningCostPaper(benchmark::State& state) {
  const TuningProblem p =
      paper_problem({"paper-exp1", "paper-exp2"}, static_cast<int>(state.range(0)));
  const CostFunction cost(p, p.cascades[0]);
  for (auto _ : state) {
    const Evaluation e = cost.evaluate_scenario_gains();
    benchmark::DoNotOptimize(e.cost);
  }
  state.counters["simulations"] = cost.simulations_per_evaluation();
}
BENCHMARK(BM_TuningCostPaper)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond);

void BM_TuningCostRobust16(benchmark::State& state) {
  TuningProblem p = paper_problem({"paper-exp1"}, static_cast<int>(state.range(0)));
  RobustOptions robust;
  robust.samples = 16;
  robust.phi_spread = 0.2;
  p.robust = robust;
  const CostFunction cost(p, p.cascades[0]);
  for (auto _ : state) {
    const Evaluation e = cost.evaluate_scenario_gains();
    benchmark::DoNotOptimize(e.cost);
  }
  state.counters["simulations"] = cost.simulations_per_evaluation();
}
BENCHMARK(BM_TuningCostRobust16)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond);

}  // namespace
