// libFuzzer target: the sweep-file reader (docs/formats.md §3).
#include "fuzz_common.hpp"
#include "formtune/formats/sweep_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return formtune::fuzz::run_reader([&] {
    const auto p = formtune::parse_sweep(
        formtune::parse_yaml(formtune::fuzz::text_of(data, size), "fuzz.yaml"),
        formtune::YamlReader("fuzz.yaml"), "/nonexistent");
    (void)p;
  });
}
