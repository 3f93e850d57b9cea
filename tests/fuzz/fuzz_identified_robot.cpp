// libFuzzer target: the identified-robot file reader (docs/formats.md §5).
#include "fuzz_common.hpp"
#include "formtune/formats/identified_robot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = formtune::fuzz::file_of(data, size, "-robot.yaml");
  return formtune::fuzz::run_reader([&] { (void)formtune::read_identified_robot(path); });
}
