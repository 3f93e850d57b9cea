// Conversions between Python objects and the C++ side of the bindings:
// Python dicts/lists/scalars to the YAML documents the file readers take (so
// a dict goes through exactly the validation and messages of a file), and
// the program's JSON objects to Python dicts.
#pragma once

#include <pybind11/pybind11.h>
#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>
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
/// "<label>: <key path>: expected …, got a Python '<type>'".
YAML::Node to_yaml(const pybind11::handle& value, const std::string& label);

/// The JSON value as Python objects (dict, list, float, int, bool, str, None).
pybind11::object to_python(const nlohmann::json& value);

}  // namespace formtune::python
