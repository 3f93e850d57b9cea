// Shared by the libFuzzer targets (scripts/fuzz.sh): the input as text or as
// a file, and the rule every reader must keep — bad input is an InputError,
// anything else (another exception, a crash, a sanitizer report) is a bug.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "formtune/models/errors.hpp"

namespace formtune::fuzz {

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Writes the input to a per-process file (readers that take a path).
inline std::string file_of(const std::uint8_t* data, std::size_t size, const char* suffix) {
  static const std::string path = "/tmp/formtune-fuzz-" + std::to_string(::getpid()) + suffix;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  if (std::fclose(f) != 0) std::abort();
  return path;
}

/// Runs a reader: InputError is the expected refusal; any other exception
/// escapes and libFuzzer reports it as a crash.
template <typename Read>
int run_reader(Read&& read) {
  try {
    read();
  } catch (const InputError& e) {
    const std::string message = e.what();
    // A message is one line (docs/formats.md §8).
    if (message.find('\n') != std::string::npos) std::abort();
  }
  return 0;
}

}  // namespace formtune::fuzz
