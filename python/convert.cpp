#include "convert.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/yaml_reader.hpp"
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
  static PyObject* mapping =
      py::object(py::module_::import("collections.abc").attr("Mapping")).release().ptr();
  return PyObject_IsInstance(value.ptr(), mapping) == 1;
}

/// A scalar as the parser makes it: plain ("?", what the reader takes as a
/// number or a bool) or quoted ("!", always text).
YAML::Node scalar(const std::string& text, bool plain) {
  YAML::Node node(text);
  node.SetTag(plain ? "?" : "!");
  return node;
}

/// One conversion's state: its node count and the containers being
/// converted, from the top down to the current one (a dict or list met again
/// while it is open contains itself).
struct Conversion {
  const std::string& label;
  std::size_t nodes = 0;
  std::vector<PyObject*> open;
};

/// Marks a container open for as long as its items are converted.
class Open {
 public:
  Open(Conversion& c, PyObject* o) : c_(c) { c_.open.push_back(o); }
  ~Open() { c_.open.pop_back(); }
  Open(const Open&) = delete;
  Open& operator=(const Open&) = delete;

 private:
  Conversion& c_;
};

/// Where a converted node goes: under a key of a map, appended to a
/// sequence, or (neither) the document itself. A container is placed before
/// its items are converted, so that every node joins the document's memory
/// as it is made (yaml-cpp merges a finished subtree's node set into its
/// parent's when it is attached, once per level when built bottom-up), and
/// a mapping's items are inserted without a search for an equal key.
struct Slot {
  YAML::Node* parent;
  const std::string* key;
};

void place(const Slot& slot, const YAML::Node& node) {
  if (slot.key)
    slot.parent->force_insert(*slot.key, node);  // the keys of a Python mapping are distinct
  else if (slot.parent->IsSequence())
    slot.parent->push_back(node);
  else
    *slot.parent = node;
}

/// Converts `value` into `slot`, or with no slot only checks it (types, keys,
/// cycles, depth, node count) and makes no node: to_yaml checks first, so a
/// value beyond a limit is refused before a node is made (a yaml-cpp node
/// costs a few hundred bytes).
void convert(const py::handle& value, const Slot* slot, Conversion& c, const std::string& path,
             int depth) {
  const std::string& label = c.label;
  // The limits of a YAML file (yaml_reader.hpp), checked before any work on
  // the value: a value used in several places counts once per use, as an
  // alias does in a file.
  if (++c.nodes > kMaxYamlNodes)
    throw InputError(label + ": expands to more than " + std::to_string(kMaxYamlNodes) +
                     " nodes (a dict or list used in several places counts once per use)");
  if (depth > kMaxYamlDepth)  // as for a file: a scalar at depth 65 too
    fail(label, path, "nested deeper than " + std::to_string(kMaxYamlDepth) + " levels");
  PyObject* o = value.ptr();
  if (o == Py_None || PyBool_Check(o) || PyLong_Check(o) || PyFloat_Check(o) ||
      PyUnicode_Check(o)) {
    if (!slot) return;
    if (o == Py_None) return place(*slot, YAML::Node(YAML::NodeType::Null));
    if (PyBool_Check(o)) return place(*slot, scalar(o == Py_True ? "true" : "false", true));
    if (PyLong_Check(o)) return place(*slot, scalar(py::str(value).cast<std::string>(), true));
    if (PyFloat_Check(o)) return place(*slot, scalar(number_text(value), true));
    return place(*slot, scalar(value.cast<std::string>(), false));  // a str is text, like 'quoted
  }
  // A container: refused if it is one of its own items (at any depth).
  if (std::find(c.open.begin(), c.open.end(), o) != c.open.end())
    fail(label, path, "refers to itself (a dict or list that contains itself)");
  const Open open(c, o);
  if (is_mapping(value)) {
    YAML::Node map(slot ? YAML::NodeType::Map : YAML::NodeType::Null);
    if (slot) place(*slot, map);
    for (const py::handle item : value.attr("items")()) {
      const py::tuple pair = py::reinterpret_borrow<py::tuple>(item);
      if (!PyUnicode_Check(pair[0].ptr()))
        fail(label, path,
             "expected text keys, got the key " +
                 io::one_line(py::repr(pair[0]).cast<std::string>(), 60) + " (a Python '" +
                 type_name(pair[0]) + "')");
      const std::string key = pair[0].cast<std::string>();
      const Slot item_slot{&map, &key};
      convert(pair[1], slot ? &item_slot : nullptr, c, key_path(path, io::one_line(key, 60)),
              depth + 1);
    }
    return;
  }
  if (PyList_Check(o) || PyTuple_Check(o)) {
    YAML::Node seq(slot ? YAML::NodeType::Sequence : YAML::NodeType::Null);
    if (slot) place(*slot, seq);
    const Slot item_slot{&seq, nullptr};
    std::size_t i = 0;
    for (const py::handle item : value)
      convert(item, slot ? &item_slot : nullptr, c, index_path(path, i++), depth + 1);
    return;
  }
  // numpy arrays and scalars: through their Python equivalents (tolist()
  // gives nested lists of Python floats, ints and bools; item() one of them).
  if (py::hasattr(value, "tolist") && py::hasattr(value, "dtype"))
    return convert(value.attr("tolist")(), slot, c, path, depth);
  fail(label, path,
       "expected a dict, list, str, number, bool or None (what a YAML file holds), got a Python '" +
           type_name(value) + "'");
}

}  // namespace

YAML::Node to_yaml(const py::handle& value, const std::string& label) {
  Conversion check{label, 0, {}};
  convert(value, nullptr, check, "", 0);
  Conversion c{label, 0, {}};
  YAML::Node root;
  const Slot slot{&root, nullptr};
  convert(value, &slot, c, "", 0);
  return root;
}

std::optional<double> number_value(const py::handle& value) {
  PyObject* o = value.ptr();
  if (PyBool_Check(o) || !(PyFloat_Check(o) || PyIndex_Check(o))) return std::nullopt;
  const double v = PyFloat_AsDouble(o);
  if (v == -1.0 && PyErr_Occurred()) {  // an int too large for a double
    PyErr_Clear();
    return std::nullopt;
  }
  return v;
}

std::optional<std::uint64_t> whole_value(const py::handle& value, std::uint64_t min_value,
                                         std::uint64_t max_value) {
  PyObject* o = value.ptr();
  if (PyBool_Check(o) || !PyIndex_Check(o)) return std::nullopt;
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(o));
  if (!index) {
    PyErr_Clear();
    return std::nullopt;
  }
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (v == -1 && PyErr_Occurred()) {
    PyErr_Clear();
    return std::nullopt;
  }
  if (overflow < 0 || (overflow == 0 && v < 0)) return std::nullopt;
  std::uint64_t u = static_cast<std::uint64_t>(v);
  if (overflow > 0) {
    u = PyLong_AsUnsignedLongLong(index.ptr());
    if (PyErr_Occurred()) {  // beyond 2**64 - 1
      PyErr_Clear();
      return std::nullopt;
    }
  }
  if (u < min_value || u > max_value) return std::nullopt;
  return u;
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
