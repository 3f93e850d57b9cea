#include "convert.hpp"

#include <cmath>

#include "formtune/io/yaml_reader.hpp"
#include "formtune/models/errors.hpp"

namespace py = pybind11;

namespace formtune::python {
namespace {

[[noreturn]] void fail(const std::string& label, const std::string& path, const std::string& what) {
  throw InputError(label + ": " + (path.empty() ? std::string("(top level)") : path) + ": " + what);
}

std::string type_name(const py::handle& value) {
  return py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>();
}

/// The text a YAML file would hold for this float: Python's repr (the
/// shortest text that reads back as the same double, so messages quote it as
/// the user wrote it), with YAML's spelling of the non-finite values.
std::string number_text(const py::handle& value) {
  const double v = PyFloat_AsDouble(value.ptr());
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return py::repr(py::float_(v)).cast<std::string>();  // a plain float's repr (not a subclass's)
}

bool is_mapping(const py::handle& value) {
  if (PyDict_Check(value.ptr())) return true;
  static PyObject* mapping = py::object(py::module_::import("collections.abc").attr("Mapping")).release().ptr();
  return PyObject_IsInstance(value.ptr(), mapping) == 1;
}

/// A scalar as the parser makes it: plain ("?", what the reader takes as a
/// number or a bool) or quoted ("!", always text).
YAML::Node scalar(const std::string& text, bool plain) {
  YAML::Node node(text);
  node.SetTag(plain ? "?" : "!");
  return node;
}

YAML::Node convert(const py::handle& value, const std::string& label, const std::string& path) {
  PyObject* o = value.ptr();
  if (o == Py_None) return YAML::Node(YAML::NodeType::Null);
  if (PyBool_Check(o)) return scalar(o == Py_True ? "true" : "false", true);
  if (PyLong_Check(o)) return scalar(py::str(value).cast<std::string>(), true);
  if (PyFloat_Check(o)) return scalar(number_text(value), true);
  if (PyUnicode_Check(o)) return scalar(value.cast<std::string>(), false);  // a str is text, like 'quoted
  if (is_mapping(value)) {
    YAML::Node map(YAML::NodeType::Map);
    for (const py::handle item : value.attr("items")()) {
      const py::tuple pair = py::reinterpret_borrow<py::tuple>(item);
      if (!PyUnicode_Check(pair[0].ptr()))
        fail(label, path, "expected text keys, got the key " + py::repr(pair[0]).cast<std::string>() +
                              " (a Python '" + type_name(pair[0]) + "')");
      const std::string key = pair[0].cast<std::string>();
      map[key] = convert(pair[1], label, key_path(path, key));
    }
    return map;
  }
  if (PyList_Check(o) || PyTuple_Check(o)) {
    YAML::Node seq(YAML::NodeType::Sequence);
    std::size_t i = 0;
    for (const py::handle item : value) seq.push_back(convert(item, label, index_path(path, i++)));
    return seq;
  }
  // numpy arrays and scalars: through their Python equivalents (tolist()
  // gives nested lists of Python floats, ints and bools; item() one of them).
  if (py::hasattr(value, "tolist") && py::hasattr(value, "dtype"))
    return convert(value.attr("tolist")(), label, path);
  fail(label, path,
       "expected a dict, list, str, number, bool or None (what a YAML file holds), got a Python '" +
           type_name(value) + "'");
}

}  // namespace

YAML::Node to_yaml(const py::handle& value, const std::string& label) {
  return convert(value, label, "");
}

py::object to_python(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(value.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(value.get<long long>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(value.get<unsigned long long>());
    case nlohmann::json::value_t::number_float: return py::float_(value.get<double>());
    case nlohmann::json::value_t::string: return py::str(value.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list list;
      for (const auto& item : value) list.append(to_python(item));
      return list;
    }
    case nlohmann::json::value_t::object: {
      py::dict dict;
      for (const auto& [key, item] : value.items()) dict[py::str(key)] = to_python(item);
      return dict;
    }
    default: return py::none();
  }
}

}  // namespace formtune::python
