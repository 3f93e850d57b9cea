// libFuzzer target: the pose log reader and the reader of identification
// logs that may hold a `segment` column (docs/formats.md §4), the files
// `log from-poses` reads and writes and `identify` reads.
#include "fuzz_common.hpp"
#include "formtune/formats/pose_log_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = formtune::fuzz::file_of(data, size, "-poses.csv");
  formtune::fuzz::run_reader([&] { (void)formtune::read_pose_log(path); });
  return formtune::fuzz::run_reader([&] { (void)formtune::read_identification_logs(path); });
}
