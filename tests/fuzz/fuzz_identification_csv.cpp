// libFuzzer target: the identification log and command log readers
// (docs/formats.md §4).
#include "fuzz_common.hpp"
#include "formtune/formats/identification_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = formtune::fuzz::file_of(data, size, "-log.csv");
  formtune::fuzz::run_reader([&] { (void)formtune::read_identification_log(path); });
  return formtune::fuzz::run_reader([&] { (void)formtune::read_command_log(path); });
}
