// Identification: equation error and output error on the judged log
// size (2 min at 50 Hz) and on 10 min at 100 Hz (target: under 2 s).
//   build/formtune_bench --benchmark_filter=Identify
#include <benchmark/benchmark.h>

#include <map>

#include "formtune/tuning/identification/excitation.hpp"
#include "formtune/tuning/identification/identification.hpp"

namespace {

using namespace formtune;
using namespace formtune::identification;

// One log per (duration, rate), made once: the benchmark times the fit only.
const IdentificationLog& bench_log(double duration_s, double rate_hz) {
  static std::map<std::pair<double, double>, IdentificationLog> logs;
  auto it = logs.find({duration_s, rate_hz});
  if (it == logs.end()) {
    ExcitationSettings o;
    o.duration_s = duration_s;
    o.rate_hz = rate_hz;
    o.noise_u = o.noise_w = 0.01;
    o.seed = 2024;
    it = logs.emplace(std::make_pair(duration_s, rate_hz),
                      excite(phi_sets::paper(), make_commands(o), o))
             .first;
  }
  return it->second;
}

void identify_bench(benchmark::State& state, Method method, double duration_s, double rate_hz) {
  const IdentificationLog& log = bench_log(duration_s, rate_hz);
  IdentificationSettings o;
  o.method = method;
  double phi1 = 0.0;
  for (auto _ : state) {
    // identify() has effects the compiler cannot drop (allocation, Ceres), so no
    // DoNotOptimize is needed (and on a double it clobbered the value with GCC 12).
    const IdentificationReport r = identify({log}, {}, o);
    phi1 = r.phi[0];
  }
  state.counters["samples"] = static_cast<double>(log.size());
  state.counters["phi1_rel_err"] = phi1 / phi_sets::paper()[0] - 1.0;
}

void BM_IdentifyEquationError_2min_50Hz(benchmark::State& s) {
  identify_bench(s, Method::kEquationError, 120, 50);
}
void BM_IdentifyOutputError_2min_50Hz(benchmark::State& s) {
  identify_bench(s, Method::kOutputError, 120, 50);
}
void BM_IdentifyEquationError_10min_100Hz(benchmark::State& s) {
  identify_bench(s, Method::kEquationError, 600, 100);
}
void BM_IdentifyOutputError_10min_100Hz(benchmark::State& s) {
  identify_bench(s, Method::kOutputError, 600, 100);
}

// Ceres solves on several threads: wall-clock time is the figure that matters.
BENCHMARK(BM_IdentifyEquationError_2min_50Hz)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_IdentifyOutputError_2min_50Hz)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_IdentifyEquationError_10min_100Hz)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_IdentifyOutputError_10min_100Hz)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
