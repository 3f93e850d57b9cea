// Conversions between Python objects and the C++ side of the bindings:
// Python dicts/lists/scalars to the YAML documents the file readers take (so
// a dict goes through exactly the validation and messages of a file), and
// the program's JSON objects to Python dicts.
#pragma once

#include <pybind11/pybind11.h>
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace formtune::python {

/// The label a dict argument gets in messages, in place of a file name.
inline constexpr const char* kDictLabel = "<dict>";

/// A Python value as the YAML node a file with the same content would give:
/// a Mapping becomes a map (its keys must be str), a list, tuple or numpy
/// array a sequence, None a null, bool "true"/"false", int its decimal text,
/// float its repr (the shortest text that reads back as the same double;
/// ".inf", "-.inf", ".nan" as YAML spells them) -- all plain scalars -- and
/// str a quoted scalar (text: "0.5" as a str is not a number, as '0.5' in a
/// file is not). Anything else is an InputError
/// "<label>: <key path>: expected …, got a Python '<type>'", and so is what a
/// file could not hold: a dict or list that contains itself ("refers to
/// itself"), nesting deeper than kMaxYamlDepth and more than kMaxYamlNodes
/// nodes, a dict or list used in several places counting once per use
/// (yaml_reader.hpp). Each limit is checked before any work beyond it.
YAML::Node to_yaml(const pybind11::handle& value, const std::string& label);

/// A Python number argument (int, float, numpy integer or float64; not a
/// bool) as a double; nullopt if it is not one or is an int beyond a double.
std::optional<double> number_value(const pybind11::handle& value);
/// A Python whole-number argument (int or numpy integer; not a bool) if it
/// is in [min_value, max_value]; nullopt otherwise (also for 2**70 or -1).
std::optional<std::uint64_t> whole_value(const pybind11::handle& value, std::uint64_t min_value,
                                         std::uint64_t max_value);

/// The JSON value as Python objects (dict, list, float, int, bool, str, None).
pybind11::object to_python(const nlohmann::json& value);

}  // namespace formtune::python
