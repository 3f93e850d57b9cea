// formtune.simulate and formtune.scenario_dict: scenarios from paths, preset
// names or dicts (convert.hpp), and one closed-loop run with the GIL released.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cctype>
#include <cmath>
#include <filesystem>

#include "arguments.hpp"
#include "arrays.hpp"
#include "bindings.hpp"
#include "convert.hpp"
#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/controller_file.hpp"
#include "formtune/formats/result_output.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/formats/yaml_reader.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/models/presets.hpp"
#include "formtune/simulation/simulator.hpp"
#include "run_control.hpp"

namespace py = pybind11;

namespace formtune::python {

std::optional<std::string> controller_argument(const py::handle& value) {
  if (value.is_none()) return std::nullopt;
  if (PyUnicode_Check(value.ptr())) return value.cast<std::string>();
  return one_line(py::repr(value).cast<std::string>(), 60);
}

Scenario scenario_argument(const py::handle& scenario, const std::optional<std::string>& controller,
                           const std::string& function, std::string& source) {
  if (controller && !parse_cascade_name(*controller))
    parse_cascade(*controller, "controller", YamlReader(function));  // throws the program's message
  if (is_path(scenario)) {
    const std::string path = path_text(scenario, function, "scenario");
    source = scenario_label(path);
    return load_scenario(path, controller);
  }
  if (is_mapping(scenario)) {
    source = kDictLabel;
    const YAML::Node root = to_yaml(scenario, kDictLabel);
    return parse_scenario(root, YamlReader(kDictLabel), controller);
  }
  fail_argument(
      function, "scenario",
      "expected a scenario file path, a preset name (" +
          [] {
            std::string names;
            for (const auto& p : scenario_presets())
              names += (names.empty() ? "" : ", ") + std::string(p.name);
            return names;
          }() +
          ") or a dict with the scenario keys, got " + describe(scenario));
}

namespace {
/// The trace as one float64 array per CSV column (docs/model.md §5.5 names).
py::dict trace_arrays(const SimulationResult& r) {
  const std::vector<std::string> names = trace_columns(r.variables);
  const auto q_size = static_cast<Eigen::Index>(r.variables.size());
  const auto n = static_cast<py::ssize_t>(r.trace.size());
  std::vector<py::array_t<double>> columns;
  std::vector<double*> data;
  for (std::size_t c = 0; c < names.size(); ++c) {
    columns.emplace_back(n);
    data.push_back(columns.back().mutable_data());
  }
  for (py::ssize_t k = 0; k < n; ++k) {
    const TraceSample& s = r.trace[static_cast<std::size_t>(k)];
    std::size_t c = 0;
    data[c++][k] = s.t_s;
    for (Eigen::Index j = 0; j < q_size; ++j) data[c++][k] = s.q(j);
    for (Eigen::Index j = 0; j < q_size; ++j) data[c++][k] = s.q_d(j);
    for (const auto& robot : s.robots)
      for (int j = 0; j < 5; ++j) data[c++][k] = robot(j);
    for (Eigen::Index j = 0; j < q_size; ++j) data[c++][k] = s.U_c(j);
    for (Eigen::Index j = 0; j < q_size; ++j) data[c++][k] = s.U_ref(j);
  }
  py::dict out;
  for (std::size_t c = 0; c < names.size(); ++c) out[py::str(names[c])] = columns[c];
  return out;
}

/// (result, source, trace): the library's SimulationResult (bound below,
/// without its trace rows), the scenario's label, and the trace as arrays
/// (None without trace=True).
py::tuple simulate_py(const py::object& scenario_arg, const py::object& controller, bool trace,
                      const py::object& trace_interval) {
  const std::string function = "formtune.simulate";
  std::string source;
  const Scenario scenario =
      scenario_argument(scenario_arg, controller_argument(controller), function, source);
  // The program's plausibility warnings (values most likely in other units),
  // as Python warnings before the run.
  for (const std::string& w : scenario.plausibility_warnings())
    if (PyErr_WarnEx(PyExc_UserWarning, (source + ": " + w).c_str(), 1) != 0)
      throw py::error_already_set();  // warnings turned into errors
  SimulateOptions options;
  options.record_trace = trace;
  options.trace_interval_s = positive_argument(trace_interval, function, "trace_interval");
  if (trace)
    if (const std::string why = trace_size_problem(scenario, options); !why.empty())
      fail_argument(function, "trace_interval", why);
  RunControl control;
  options.stop = &control.stop;
  SimulationResult result = run_released(control, [&] { return simulate(scenario, options); });
  if (control.signal_seen.load()) deliver_sigint();
  py::object rows = trace ? py::object(trace_arrays(result)) : py::object(py::none());
  result.trace = {};  // the arrays hold it; the result would keep a second copy
  return py::make_tuple(std::move(result), source, rows);
}

/// formtune::SimulationResult and its Metrics as read-only classes.
void bind_simulation_result(py::module_& m) {
  py::class_<Metrics>(m, "Metrics",
                      "formtune::Metrics: integrals over the run of the formation error q~ "
                      "(theta wrapped), per component d1 d2 beta xc yc theta (docs/model.md §6).")
      .def_property_readonly(
          "ise", [](const Metrics& x) { return vector_array(x.ise); },
          "∫ q~_j² dt, a float64 array (6,).")
      .def_property_readonly(
          "iae", [](const Metrics& x) { return vector_array(x.iae); },
          "∫ |q~_j| dt, a float64 array (6,).")
      .def_property_readonly(
          "itae", [](const Metrics& x) { return vector_array(x.itae); },
          "∫ t |q~_j| dt, a float64 array (6,).")
      .def_readonly("effort", &Metrics::effort, "∫ |U_ref|² dt, the six commands as sent.");
  py::class_<SimulationResult>(
      m, "SimulationResult",
      "formtune::SimulationResult, what the library's simulate() returns (without the trace, "
      "which formtune.simulate returns as arrays); formtune.SimulationResult reads it.")
      .def_property_readonly(
          "status", [](const SimulationResult& r) { return std::string(status_name(r.status)); },
          "\"ok\" or the failure kind (docs/model.md §5.4).")
      .def_property_readonly("ok", &SimulationResult::ok, "status == \"ok\".")
      .def_readonly("message", &SimulationResult::message,
                    "\"\" when ok, else \"t = … s: reason\".")
      .def_readonly("failure_time_s", &SimulationResult::failure_time_s,
                    "When the run failed [s] (meaningless when ok).")
      .def_readonly("controller", &SimulationResult::controller, "The cascade's name.")
      .def_readonly("sampled", &SimulationResult::sampled, "Sampled mode (else continuous).")
      .def_readonly("variables", &SimulationResult::variables,
                    "The names of q's variables in order: d1, d2, beta, xc, yc, theta for the "
                    "triangle; rho1, bx2, by2, …, xc, yc, theta for N robots (reference.shape).")
      .def_readonly("metrics", &SimulationResult::metrics, "The Metrics (of the part run).")
      .def_readonly("final_time_s", &SimulationResult::final_time_s, "The end time [s].")
      .def_property_readonly(
          "final_q", [](const SimulationResult& r) { return vector_array(r.final_q); },
          "q at the end, a float64 array (2N,): the variables of .variables.")
      .def_property_readonly(
          "final_robots", [](const SimulationResult& r) { return robots_array(r.final_robots); },
          "x, y, psi, u, w of the robots at the end, a float64 array (N, 5).")
      .def_readonly("steps", &SimulationResult::steps, "Integrator steps, over all restarts.")
      .def_readonly("rhs_evaluations", &SimulationResult::rhs_evaluations, "Right-hand side calls.")
      .def_readonly("restarts", &SimulationResult::restarts, "Integrator (re)starts.")
      .def(
          "to_json",
          [](const SimulationResult& r) {
            return to_python(r.ok() ? simulation_json(r) : simulation_failure_json(r));
          },
          "The object `formtune simulate --json` prints for this run (formats/result_output.hpp).");
}

/// A scenario file's or a preset's content as plain Python values: mappings,
/// lists, and scalars read as the strict reader reads them (decimal numbers
/// as float, or int when written without a fraction or exponent; true/false
/// as bool; anything else as str).
py::object yaml_to_python(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return py::none();
  if (node.IsMap()) {
    py::dict d;
    for (const auto& entry : node)
      d[py::str(entry.first.as<std::string>())] = yaml_to_python(entry.second);
    return d;
  }
  if (node.IsSequence()) {
    py::list l;
    for (const auto& item : node) l.append(yaml_to_python(item));
    return l;
  }
  const std::string& text = node.Scalar();
  if (text == "true") return py::bool_(true);
  if (text == "false") return py::bool_(false);
  bool integral = !text.empty();
  for (std::size_t i = 0; i < text.size(); ++i)
    integral = integral && (std::isdigit(static_cast<unsigned char>(text[i])) ||
                            (i == 0 && (text[i] == '-' || text[i] == '+')));
  if (integral && text.size() < 16 && text != "-" && text != "+") return py::int_(std::stoll(text));
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) return py::float_(v);
  } catch (const std::exception&) {
  }
  return py::str(text);
}

/// The paths the scenario reader takes relative to the scenario file's
/// directory (controller.from, robot.phi.from, robot.phi_model.from,
/// reference.file) replaced by the paths it opens (path_beside, as
/// parse_scenario does), so that the dict, whose paths simulate() takes
/// relative to the working directory, names the same files.
void resolve_paths_beside(YAML::Node root, const std::filesystem::path& base_dir) {
  // Only keys that are there: a non-const YAML::Node's [] would add a missing one.
  auto has = [](const YAML::Node& node, const char* key) {
    return node.IsMap() && static_cast<bool>(node[key]);
  };
  auto resolve = [&](YAML::Node node, const char* key) {
    if (has(node, key) && node[key].IsScalar())
      node[key] = path_beside(node[key].Scalar(), base_dir);
  };
  if (has(root, "controller")) resolve(root["controller"], "from");
  if (has(root, "reference")) resolve(root["reference"], "file");
  if (has(root, "robot")) {
    const YAML::Node robot = root["robot"];
    for (const char* key : {"phi", "phi_model"})
      if (has(robot, key)) resolve(robot[key], "from");
  }
}

py::object scenario_dict_py(const py::object& scenario) {
  const std::string function = "formtune.scenario_dict";
  if (!is_path(scenario))
    fail_argument(function, "scenario",
                  "expected a scenario file path or a preset name, got " + describe(scenario));
  const std::string path = path_text(scenario, function, "scenario");
  load_scenario(path);  // the same validation as simulate, so the dict is a valid scenario
  if (!io::path_exists(path))
    if (const PresetText* preset = find_scenario_preset(path))
      return yaml_to_python(parse_yaml(std::string(preset->yaml), scenario_label(path)));
  YAML::Node root = load_yaml_file(path);
  resolve_paths_beside(root, std::filesystem::path(path).parent_path());
  return yaml_to_python(root);
}

}  // namespace

void bind_simulate(py::module_& m) {
  bind_simulation_result(m);
  m.def("simulate", &simulate_py, py::arg("scenario"), py::arg("controller") = py::none(),
        py::arg("trace") = false, py::arg("trace_interval") = 0.1);
  m.def("scenario_dict", &scenario_dict_py, py::arg("scenario"));
}

}  // namespace formtune::python
