// libFuzzer target: the sweep history reader of --resume (docs/formats.md
// §7) against a fixed sweep (2 controllers x 3 points).
#include "fuzz_common.hpp"
#include "formtune/formats/sweep_history.hpp"
#include "formtune/formats/sweep_yaml.hpp"

namespace {
const formtune::tuning::SweepProblem& problem() {
  static const formtune::tuning::SweepProblem p = formtune::parse_sweep(
      formtune::parse_yaml(
          "scenario: paper-exp1\ncontrollers: [pd, pd-smcv]\n"
          "perturbation: {disturbance_factor: {from: 1, to: 3, points: 3, time: 1}}\n",
          "fuzz-problem.yaml"),
      formtune::YamlReader("fuzz-problem.yaml"), ".");
  return p;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = formtune::fuzz::file_of(data, size, "-sweep-history.csv");
  return formtune::fuzz::run_reader(
      [&] { (void)formtune::tuning::load_sweep_history(path, problem()); });
}
