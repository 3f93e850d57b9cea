// libFuzzer target: the tuning history reader of --resume (docs/formats.md
// §7) against a fixed two-cascade problem. The seeds start with its header
// and fingerprint so that the fuzzer reaches the rows.
#include "fuzz_common.hpp"
#include "formtune/formats/tuning_history.hpp"
#include "formtune/formats/tuning_yaml.hpp"

namespace {
const formtune::tuning::TuningProblem& problem() {
  static const formtune::tuning::TuningProblem p = formtune::parse_tuning(
      formtune::parse_yaml("scenarios: [paper-exp1]\ncontroller: [pd, pd-smcv]\n"
                           "tune: {k1: {lower: 0.1, upper: 20}, kV: {lower: 0.05, upper: 10, "
                           "per_component: true}}\n",
                           "fuzz-problem.yaml"),
      formtune::YamlReader("fuzz-problem.yaml"), ".");
  return p;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = formtune::fuzz::file_of(data, size, "-history.csv");
  return formtune::fuzz::run_reader(
      [&] { (void)formtune::tuning::load_resume_history(path, problem()); });
}
