#include "formtune/simulation/reproduce.hpp"

#include "formtune/simulation/detail/parallel_for.hpp"

namespace formtune {

std::optional<Vec6> paper_ise(const std::string& experiment, const std::string& controller) {
  // Table 1: path following without disturbance (paper-exp1).
  static const std::map<std::string, std::array<double, 6>> table1 = {
      {"pd", {0.536, 2.034, 0.719, 207.505, 10.258, 0.453}},
      {"pd-di", {0.361, 1.770, 0.617, 187.605, 7.691, 0.319}},
      {"pd-smcv", {0.481, 1.358, 1.104, 156.313, 6.212, 0.480}},
      {"smc", {0.476, 1.960, 0.479, 38.100, 4.479, 0.727}},
      {"smc-smcv", {6.195, 1.377, 1.494, 44.890, 4.940, 0.599}},
  };
  // Table 2: with the disturbance k = 15 from t = 50 s (paper-exp2).
  static const std::map<std::string, std::array<double, 6>> table2 = {
      {"pd", {0.3726, 2.0811, 0.7767, 1.80e3, 708.0329, 0.3766}},
      {"pd-di", {0.3307, 1.8614, 0.5798, 328.021, 99.8266, 0.2986}},
      {"pd-smcv", {0.211, 1.93, 0.3269, 79.8945, 8.5865, 0.2118}},
      {"smc", {20.4928, 1.4243, 2.8142, 221.6967, 269.3052, 0.9635}},
      {"smc-smcv", {1.3112, 1.5882, 0.557, 275.4384, 335.2991, 0.271}},
  };
  const auto* table = experiment == "paper-exp1"   ? &table1
                      : experiment == "paper-exp2" ? &table2
                                                   : nullptr;
  if (!table) return std::nullopt;
  const auto it = table->find(controller);
  if (it == table->end()) return std::nullopt;
  return Vec6(Eigen::Map<const Vec6>(it->second.data()));
}

std::vector<ExperimentRun> run_study(
    const std::vector<std::pair<std::string, Scenario>>& experiments,
    const SimulateOptions& options, int threads) {
  std::vector<ExperimentRun> runs;
  std::vector<Scenario> scenarios;
  runs.reserve(experiments.size() * kCascadeNames.size());
  scenarios.reserve(experiments.size() * kCascadeNames.size());
  for (const auto& [name, scenario] : experiments) {
    for (const auto cascade : kCascadeNames) {
      runs.push_back({name, std::string(cascade), {}});
      scenarios.emplace_back(scenario).controller.kind = *parse_cascade_name(cascade);
    }
  }
  // Each run is independent and writes only its own slot: the results do not
  // depend on the number of threads or on scheduling.
  parallel_for(static_cast<int>(runs.size()), std::max(1, threads),
               [&](int i) { runs[i].result = simulate(scenarios[i], options); });
  return runs;
}

}  // namespace formtune
