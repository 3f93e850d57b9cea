// libFuzzer target: the tuning-file reader (docs/formats.md §2). Scenario
// paths resolve against /nonexistent, so only presets load.
#include "fuzz_common.hpp"
#include "formtune/formats/tuning_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return formtune::fuzz::run_reader([&] {
    const auto p = formtune::parse_tuning(
        formtune::parse_yaml(formtune::fuzz::text_of(data, size), "fuzz.yaml"),
        formtune::YamlReader("fuzz.yaml"), "/nonexistent");
    (void)p;
  });
}
