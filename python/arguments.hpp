// The arguments of the module's functions: what a Python value is (a path, a
// mapping), checked counts and numbers, and the one-line InputError
// "formtune.<function>: <argument>: expected …, got <value> (a Python '<type>')".
#pragma once

#include <pybind11/pybind11.h>

#include <cstdint>
#include <optional>
#include <string>

namespace formtune::python {

/// "2 (a Python 'int')": the value's repr, bounded (Python refuses to print
/// an int of more than 4300 digits).
std::string describe(const pybind11::handle& value);

/// Throws InputError "<function>: <argument>: <what>".
[[noreturn]] void fail_argument(const std::string& function, const std::string& argument,
                                const std::string& what);

/// A str or an os.PathLike.
bool is_path(const pybind11::handle& value);
/// os.fspath(value) as UTF-8 bytes. Throws InputError "FUNCTION: ARGUMENT:
/// …" (a ValueError in Python) for a path that is not text, holds a NUL
/// character (the system would cut the path there and open another file) or
/// is not valid UTF-8 (a surrogate-escaped name), instead of a bare cast error.
std::string path_text(const pybind11::handle& value, const std::string& function,
                      const std::string& argument);
/// A dict or a collections.abc.Mapping.
bool is_mapping(const pybind11::handle& value);

/// The largest count an argument takes (threads, evaluations, iterations).
inline constexpr std::uint64_t kMaxCountArgument = 1000000000;

/// None, or a whole number in [1, kMaxCountArgument] (an int or a numpy
/// integer; bool refused: True is not a thread count).
std::optional<int> whole_number_argument(const pybind11::handle& value, const std::string& function,
                                         const std::string& argument);

/// A finite number > 0 (an int or a float, not a bool).
double positive_argument(const pybind11::handle& value, const std::string& function,
                         const std::string& argument);

/// Writes `text` through a temporary file beside `path`, renamed into place
/// (formats/atomic_file.hpp).
void write_file_atomically(const std::string& path, const std::string& text,
                           const std::string& what);

}  // namespace formtune::python
