// libFuzzer target: the controller file reader (docs/formats.md §6), the file
// `tune --out` writes and a robot's program loads.
#include "fuzz_common.hpp"
#include "formtune/formats/controller_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = formtune::fuzz::file_of(data, size, "-controller.yaml");
  return formtune::fuzz::run_reader([&] { (void)formtune::load_controller_file(path); });
}
