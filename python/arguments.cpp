// Checking the module's arguments (arguments.hpp).
#include "arguments.hpp"

#include <cmath>

#include "convert.hpp"
#include "formtune/formats/atomic_file.hpp"
#include "formtune/models/errors.hpp"

namespace py = pybind11;

namespace formtune::python {
namespace {

std::string type_name(const py::handle& value) {
  return py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>();
}

}  // namespace

std::string describe(const py::handle& value) {
  std::string shown;
  try {
    shown = one_line(py::repr(value).cast<std::string>(), 60);
  } catch (const py::error_already_set&) {
    shown = "a value without a repr";
  }
  return shown + " (a Python '" + type_name(value) + "')";
}

void fail_argument(const std::string& function, const std::string& argument,
                   const std::string& what) {
  throw InputError(function + ": " + argument + ": " + what);
}

bool is_path(const py::handle& value) {
  if (PyUnicode_Check(value.ptr())) return true;
  static PyObject* path_like =
      py::object(py::module_::import("os").attr("PathLike")).release().ptr();
  return PyObject_IsInstance(value.ptr(), path_like) == 1;
}

std::string path_text(const py::handle& value, const std::string& function,
                      const std::string& argument) {
  const py::object path = py::module_::import("os").attr("fspath")(value);
  if (!PyUnicode_Check(path.ptr()))
    fail_argument(function, argument, "expected a path as str, got " + describe(value));
  Py_ssize_t size = 0;
  const char* utf8 = PyUnicode_AsUTF8AndSize(path.ptr(), &size);
  if (!utf8) {
    PyErr_Clear();
    fail_argument(function, argument,
                  "expected a path that is valid UTF-8 (not a surrogate-escaped name), got " +
                      describe(value));
  }
  std::string text(utf8, static_cast<std::size_t>(size));
  if (text.find('\0') != std::string::npos)
    fail_argument(function, argument,
                  "a path cannot hold a NUL character (the system would open the path cut "
                  "there), got " +
                      describe(value));
  return text;
}

bool is_mapping(const py::handle& value) {
  if (PyDict_Check(value.ptr())) return true;
  static PyObject* mapping =
      py::object(py::module_::import("collections.abc").attr("Mapping")).release().ptr();
  return PyObject_IsInstance(value.ptr(), mapping) == 1;
}

std::optional<int> whole_number_argument(const py::handle& value, const std::string& function,
                                         const std::string& argument) {
  if (value.is_none()) return std::nullopt;
  if (const auto v = whole_value(value, 1, kMaxCountArgument)) return static_cast<int>(*v);
  const bool integer = !PyBool_Check(value.ptr()) && PyIndex_Check(value.ptr());
  if (integer && py::reinterpret_borrow<py::object>(value) > py::int_(kMaxCountArgument))
    fail_argument(function, argument,
                  "expected a whole number <= " + std::to_string(kMaxCountArgument) +
                      " or None, got " + describe(value));
  fail_argument(function, argument, "expected a whole number >= 1 or None, got " + describe(value));
}

double positive_argument(const py::handle& value, const std::string& function,
                         const std::string& argument) {
  const std::optional<double> v = number_value(value);
  if (!v && (PyFloat_Check(value.ptr()) || PyIndex_Check(value.ptr())) &&
      !PyBool_Check(value.ptr()))
    fail_argument(function, argument, "expected a finite number > 0, got " + describe(value));
  if (!v) fail_argument(function, argument, "expected a number > 0, got " + describe(value));
  if (!(std::isfinite(*v) && *v > 0.0))
    fail_argument(function, argument, "expected a finite number > 0, got " + describe(value));
  return *v;
}

void write_file_atomically(const std::string& path, const std::string& text,
                           const std::string& what) {
  io::write_file_atomically(path, what, [&](std::ostream& out) { out << text; });
}

}  // namespace formtune::python
