// The cost of the control step and of one closed-loop episode (issue 2's
// speed targets). Fixtures own preallocated state; nothing is allocated in
// the timed loops of the control step.
#include <benchmark/benchmark.h>

#include "io/scenario_yaml.hpp"
#include "simulation/simulator.hpp"

namespace {

using namespace formtune;

/// The full cascade control step for three robots: outer law with its AD
/// derivative, inner law — what the continuous-mode right-hand side calls.
void BM_ControlStepContinuous(benchmark::State& state, const char* cascade) {
  const Scenario s = load_scenario("paper-exp1", std::string(cascade));
  const CascadeController controller(cascade_config(s));
  FormationState x;
  for (int i = 0; i < 3; ++i) {
    x.h(2 * i) = s.initial[i](0);
    x.h(2 * i + 1) = s.initial[i](1);
    x.psi(i) = s.initial[i](2);
  }
  x.U << 0.1, 0.02, 0.12, -0.01, 0.09, 0.03;
  const Vec6 z_F = Vec6::Constant(0.01), z_V = Vec6::Constant(0.02);
  const ReferenceSample ref = evaluate_reference(s.reference, 3.0);
  ControlOutput out;
  for (auto _ : state) {
    controller.step_continuous(x, z_F, z_V, ref, out);
    benchmark::DoNotOptimize(out.U_ref.data());
    benchmark::ClobberMemory();
  }
}

void BM_Episode(benchmark::State& state, const char* preset, const char* cascade, double Ts) {
  Scenario s = load_scenario(preset, std::string(cascade));
  if (Ts > 0) s.simulation.sample_time_s = Ts;
  long steps = 0;
  for (auto _ : state) {
    const SimulationResult r = simulate(s);
    if (!r.ok()) state.SkipWithError(r.message.c_str());
    steps = r.steps;
    benchmark::DoNotOptimize(r.metrics.ise.data());
  }
  state.counters["steps"] = static_cast<double>(steps);
}

}  // namespace

BENCHMARK_CAPTURE(BM_ControlStepContinuous, pd, "pd");
BENCHMARK_CAPTURE(BM_ControlStepContinuous, pd_di, "pd-di");
BENCHMARK_CAPTURE(BM_ControlStepContinuous, pd_smcv, "pd-smcv");
BENCHMARK_CAPTURE(BM_ControlStepContinuous, smc, "smc");
BENCHMARK_CAPTURE(BM_ControlStepContinuous, smc_smcv, "smc-smcv");
BENCHMARK_CAPTURE(BM_ControlStepContinuous, smc_di, "smc-di");

BENCHMARK_CAPTURE(BM_Episode, exp1_pd_smcv_continuous, "paper-exp1", "pd-smcv", 0.0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, exp1_pd_smcv_sampled_0.1, "paper-exp1", "pd-smcv", 0.1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Episode, exp2_pd_smcv_continuous, "paper-exp2", "pd-smcv", 0.0)->Unit(benchmark::kMillisecond);
