// The exact derivatives of an episode's ISE and effort (simulation/sensitivity.hpp)
// against the episode itself: paper-exp1 pd-smcv with k1 shared and kV per
// channel (3 parameters, the first example of docs/tuning.md), and with
// k1 per component as well (8 parameters, two passes of the AD directions),
// continuous and sampled at Ts = 0.1. Compare with Episode/exp1/pd_smcv/*.
#include <benchmark/benchmark.h>

#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/sensitivity.hpp"

namespace formtune {

void BM_EpisodeGradient(benchmark::State& state, double Ts, bool per_component) {
  Scenario s = load_scenario("paper-exp1", std::string("pd-smcv"));
  if (Ts > 0) s.simulation.sample_time_s = Ts;
  std::vector<GainParameter> p;
  if (per_component)
    for (int k = 0; k < 6; ++k) p.push_back({"k1", k});
  else
    p.push_back({"k1", -1});
  p.push_back({"kV", 0});
  p.push_back({"kV", 1});
  long steps = 0;
  for (auto _ : state) {
    const MetricSensitivities m = simulate_sensitivities(s, p);
    if (!m.run.ok()) state.SkipWithError(m.run.message.c_str());
    steps = m.run.steps;
    benchmark::DoNotOptimize(m.ise.data());
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["parameters"] = static_cast<double>(p.size());
}

}  // namespace formtune

using formtune::BM_EpisodeGradient;

// The names are stringized macro arguments ("exp1/pd/continuous"): the
// formatter would space the slashes into them.
// clang-format off
BENCHMARK_CAPTURE(BM_EpisodeGradient, exp1/pd_smcv/continuous/3, 0.0, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EpisodeGradient, exp1/pd_smcv/continuous/8, 0.0, true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EpisodeGradient, exp1/pd_smcv/sampled_0.1/3, 0.1, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EpisodeGradient, exp1/pd_smcv/sampled_0.1/8, 0.1, true)
    ->Unit(benchmark::kMillisecond);
// clang-format on
