// libFuzzer target: the scenario reader (docs/formats.md §1).
#include "fuzz_common.hpp"
#include "formtune/formats/scenario_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return formtune::fuzz::run_reader([&] {
    const formtune::Scenario s = formtune::parse_scenario(
        formtune::parse_yaml(formtune::fuzz::text_of(data, size), "fuzz.yaml"),
        formtune::YamlReader("fuzz.yaml"));
    (void)s;
  });
}
