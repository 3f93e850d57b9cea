// formtune._formtune: the compiled half of `import formtune` (docs/python.md).
//
// Each function takes what the program takes (a path, a preset name, or a
// dict converted to the YAML document a file would hold, convert.hpp), runs
// the same library code as the program with the GIL released, and returns
// the program's --json object as Python dicts (plus numpy arrays where the
// program writes CSV). The Python package (formtune/__init__.py) wraps these
// dicts in documented result classes.
//
// Interruption: while a run holds the main thread, SIGINT raises the
// library's stop flag (SigintGuard). simulate() then lets Python's handler
// raise KeyboardInterrupt; tune() and identify() return the best so far,
// marked interrupted (as the program does, with exit status 130).
#include <glog/logging.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <sstream>

#include "convert.hpp"
#include "sampled.hpp"
#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/yaml_reader.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/models/presets.hpp"
#include "formtune/formats/result_output.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/simulator.hpp"
#ifdef FORMTUNE_PYTHON_TUNING
#include "formtune/tuning/gains/tuner.hpp"
#include "formtune/formats/tuning_json.hpp"
#include "formtune/formats/tuning_yaml.hpp"
#endif
#ifdef FORMTUNE_PYTHON_IDENTIFICATION
#include "formtune/tuning/identification/excitation.hpp"
#include "formtune/tuning/identification/identification.hpp"
#include "formtune/formats/identification_log.hpp"
#include "formtune/formats/identification_json.hpp"
#include "formtune/formats/identified_robot.hpp"
#endif

namespace py = pybind11;

namespace formtune::python {
namespace {

// ---------------------------------------------------------------------------
// Running library code with the GIL released and Ctrl-C watched.

/// What happened to a run besides its result.
struct RunControl {
  std::atomic<bool> stop{false};
  std::atomic<bool> signal_seen{false};
  /// An exception raised by a Python callback; the run was stopped and the
  /// exception is raised again in the caller.
  std::exception_ptr callback_error;
};
static_assert(std::atomic<bool>::is_always_lock_free, "the SIGINT handler needs lock-free flags");

std::atomic<RunControl*> g_interruptible{nullptr};
static_assert(std::atomic<RunControl*>::is_always_lock_free,
              "the SIGINT handler needs a lock-free pointer");

extern "C" void on_sigint(int) {
  if (RunControl* c = g_interruptible.load()) {
    c->signal_seen.store(true);
    c->stop.store(true);
  }
}

bool on_main_thread() {
  const py::module_ threading = py::module_::import("threading");
  return threading.attr("get_ident")().equal(threading.attr("main_thread")().attr("ident"));
}

/// While a run holds the calling (main) thread, SIGINT raises the library's
/// stop flag instead of Python's "signal tripped" flag, which nothing would
/// look at until the run returns. Installed only on the main thread and when
/// Python handles SIGINT (not ignored, not the default action); the previous
/// handler is restored afterwards (so nested runs, e.g. a simulate() in a
/// tune() callback, restore each other's).
class SigintGuard {
 public:
  explicit SigintGuard(RunControl& control) {
    if (!on_main_thread()) return;
    struct sigaction current {};
    sigaction(SIGINT, nullptr, &current);
    if (current.sa_handler == SIG_IGN || current.sa_handler == SIG_DFL) return;
    previous_control_ = g_interruptible.exchange(&control);
    struct sigaction action {};
    action.sa_handler = on_sigint;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_);
    installed_ = true;
  }
  ~SigintGuard() {
    if (!installed_) return;
    sigaction(SIGINT, &previous_, nullptr);
    g_interruptible.store(previous_control_);
  }
  SigintGuard(const SigintGuard&) = delete;
  SigintGuard& operator=(const SigintGuard&) = delete;

 private:
  bool installed_ = false;
  struct sigaction previous_ {};
  RunControl* previous_control_ = nullptr;
};

/// Runs `work()` on the calling thread with the GIL released and Ctrl-C
/// turned into control.stop. A callback's exception is rethrown here.
template <class Work>
auto run_released(RunControl& control, Work&& work) -> decltype(work()) {
  auto result = [&] {
    SigintGuard guard(control);
    py::gil_scoped_release release;
    return work();
  }();
  if (control.callback_error) std::rethrow_exception(control.callback_error);
  return result;
}

/// After a run stopped by Ctrl-C: Python's SIGINT handler runs now (by
/// default it raises KeyboardInterrupt, thrown here as error_already_set).
void deliver_sigint() {
  PyErr_SetInterrupt();
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

// ---------------------------------------------------------------------------
// Arguments.

std::string type_name(const py::handle& value) {
  return py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>();
}

/// "2 (a Python 'int')": the value's repr, bounded (Python refuses to print
/// an int of more than 4300 digits).
std::string describe(const py::handle& value) {
  std::string shown;
  try {
    shown = io::one_line(py::repr(value).cast<std::string>(), 60);
  } catch (const py::error_already_set&) {
    shown = "a value without a repr";
  }
  return shown + " (a Python '" + type_name(value) + "')";
}

[[noreturn]] void fail_argument(const std::string& function, const std::string& argument,
                                const std::string& what) {
  throw InputError(function + ": " + argument + ": " + what);
}

bool is_path(const py::handle& value) {
  if (PyUnicode_Check(value.ptr())) return true;
  static PyObject* path_like =
      py::object(py::module_::import("os").attr("PathLike")).release().ptr();
  return PyObject_IsInstance(value.ptr(), path_like) == 1;
}

std::string path_text(const py::handle& value) {
  return py::module_::import("os").attr("fspath")(value).cast<std::string>();
}

bool is_mapping(const py::handle& value) {
  if (PyDict_Check(value.ptr())) return true;
  static PyObject* mapping =
      py::object(py::module_::import("collections.abc").attr("Mapping")).release().ptr();
  return PyObject_IsInstance(value.ptr(), mapping) == 1;
}

/// The largest count an argument takes (threads, evaluations, iterations).
constexpr std::uint64_t kMaxCountArgument = 1000000000;

/// None, or a whole number in [1, kMaxCountArgument] (an int or a numpy
/// integer; bool refused: True is not a thread count).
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

py::array_t<double> to_array(const std::vector<double>& values) {
  py::array_t<double> a(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

/// Writes `text` through a temporary file beside `path`, renamed into place (io/atomic_file.hpp).
void write_file_atomically(const std::string& path, const std::string& text,
                           const std::string& what) {
  io::write_file_atomically(path, what, [&](std::ostream& out) { out << text; });
}

}  // namespace

// ---------------------------------------------------------------------------
// Scenarios and simulate.

std::optional<std::string> controller_argument(const py::handle& value) {
  if (value.is_none()) return std::nullopt;
  if (PyUnicode_Check(value.ptr())) return value.cast<std::string>();
  return io::one_line(py::repr(value).cast<std::string>(), 60);
}

Scenario scenario_argument(const py::handle& scenario, const std::optional<std::string>& controller,
                           const std::string& function, std::string& source) {
  if (controller && !parse_cascade_name(*controller))
    parse_cascade(*controller, "controller", YamlReader(function));  // throws the program's message
  if (is_path(scenario)) {
    const std::string path = path_text(scenario);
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
  std::vector<std::string> names = {"t"};
  for (const char* n : kFormationNames) names.emplace_back(n);
  for (const char* n : kFormationNames) names.push_back(std::string(n) + "_d");
  for (int i = 1; i <= 3; ++i)
    for (const char* n : {"x", "y", "psi", "u", "w"}) names.push_back(n + std::to_string(i));
  for (int i = 1; i <= 3; ++i) {
    names.push_back("u_c" + std::to_string(i));
    names.push_back("w_c" + std::to_string(i));
  }
  for (int i = 1; i <= 3; ++i) {
    names.push_back("u_ref" + std::to_string(i));
    names.push_back("w_ref" + std::to_string(i));
  }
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
    for (int j = 0; j < 6; ++j) data[c++][k] = s.q(j);
    for (int j = 0; j < 6; ++j) data[c++][k] = s.q_d(j);
    for (const auto& robot : s.robots)
      for (int j = 0; j < 5; ++j) data[c++][k] = robot(j);
    for (int j = 0; j < 6; ++j) data[c++][k] = s.U_c(j);
    for (int j = 0; j < 6; ++j) data[c++][k] = s.U_ref(j);
  }
  py::dict out;
  for (std::size_t c = 0; c < names.size(); ++c) out[py::str(names[c])] = columns[c];
  return out;
}

py::dict simulate_py(const py::object& scenario_arg, const py::object& controller, bool trace,
                     const py::object& trace_interval) {
  const std::string function = "formtune.simulate";
  std::string source;
  const Scenario scenario =
      scenario_argument(scenario_arg, controller_argument(controller), function, source);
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

  // The program's --json object (simulation_failure_json for a failed run),
  // and the result's fields beside it.
  py::dict out;
  out["json"] = to_python(result.ok() ? simulation_json(result) : simulation_failure_json(result));
  out["controller"] = result.controller;
  out["mode"] = result.sampled ? "sampled" : "continuous";
  out["source"] = source;
  out["status"] = status_name(result.status);
  out["message"] = result.message;
  out["failure_time"] =
      result.ok() ? py::object(py::none()) : py::object(py::float_(result.failure_time_s));
  if (trace) out["trace"] = trace_arrays(result);
  return out;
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

py::object scenario_dict_py(const py::object& scenario) {
  const std::string function = "formtune.scenario_dict";
  if (!is_path(scenario))
    fail_argument(function, "scenario",
                  "expected a scenario file path or a preset name, got " + describe(scenario));
  const std::string path = path_text(scenario);
  load_scenario(path);  // the same validation as simulate, so the dict is a valid scenario
  if (!io::path_exists(path))
    if (const PresetText* preset = find_scenario_preset(path))
      return yaml_to_python(parse_yaml(std::string(preset->yaml), scenario_label(path)));
  return yaml_to_python(load_yaml_file(path));
}

#ifdef FORMTUNE_PYTHON_TUNING
// ---------------------------------------------------------------------------
// tune

py::dict evaluation_record(const tuning::EvaluationRecord& rec) {
  py::dict d;
  d["controller"] = rec.controller;
  d["cascade_index"] = rec.cascade_index;
  d["evaluation"] = rec.index;
  d["stage"] = rec.stage;
  d["algorithm"] = rec.algorithm;
  if (rec.values.size() > 0 && rec.variables) {
    py::dict values;
    for (std::size_t i = 0; i < rec.variables->size(); ++i)
      values[py::str((*rec.variables)[i].column)] = rec.values(static_cast<Eigen::Index>(i));
    d["values"] = values;
  } else {
    d["values"] = py::none();
  }
  const tuning::Evaluation& e = *rec.evaluation;
  d["cost"] = e.cost;
  d["ok"] = e.ok;
  d["failure"] = e.failure ? py::object(py::str(status_name(*e.failure))) : py::object(py::none());
  d["failure_message"] = e.ok ? py::object(py::none()) : py::object(py::str(e.failure_message));
  d["best_cost"] =
      std::isfinite(rec.best_cost) ? py::object(py::float_(rec.best_cost)) : py::object(py::none());
  d["max_evaluations"] = rec.max_evaluations;
  d["elapsed_s"] = rec.elapsed_s;
  d["steps"] = e.steps;
  return d;
}

py::dict tune_py(const py::object& problem_arg, const py::object& threads,
                 const py::object& max_evaluations, const py::object& callback) {
  const std::string function = "formtune.tune";
  std::string source;
  tuning::TuningProblem problem;
  if (is_path(problem_arg)) {
    source = path_text(problem_arg);
    problem = load_tuning_file(source);
  } else if (is_mapping(problem_arg)) {
    source = kDictLabel;
    // Scenario paths in a dict are relative to the current directory.
    problem = parse_tuning(to_yaml(problem_arg, kDictLabel), YamlReader(kDictLabel), "");
  } else {
    fail_argument(function, "problem",
                  "expected a tuning file path or a dict with the tuning-file keys, got " +
                      describe(problem_arg));
  }
  if (const auto n = whole_number_argument(threads, function, "threads"))
    problem.optimizer.threads = *n;
  if (const auto n = whole_number_argument(max_evaluations, function, "max_evaluations"))
    problem.optimizer.max_evaluations = *n;
  if (!callback.is_none() && !PyCallable_Check(callback.ptr()))
    fail_argument(function, "callback",
                  "expected a function of one record, or None, got " + describe(callback));

  RunControl control;
  tuning::TuneOptions options;
  options.stop = &control.stop;
  bool stopped_by_callback = false;
  if (!callback.is_none())
    options.on_evaluation = [&](const tuning::EvaluationRecord& rec) {
      if (control.stop.load()) return;
      py::gil_scoped_acquire acquire;
      try {
        const py::object answer = callback(evaluation_record(rec));
        if (answer.ptr() == Py_False) {
          stopped_by_callback = true;
          control.stop.store(true);
        }
      } catch (py::error_already_set&) {
        control.callback_error = std::current_exception();
        control.stop.store(true);
      }
    };
  const std::vector<tuning::TuningResult> results =
      run_released(control, [&] { return tuning::tune(problem, options); });

  py::dict out = to_python(tuning_json(problem, results, "")).cast<py::dict>();
  bool interrupted = false;
  py::list result_list = out["results"];
  for (std::size_t i = 0; i < results.size(); ++i) {
    interrupted = interrupted || results[i].interrupted;
    py::dict r = result_list[i];
    r["interrupted"] = results[i].interrupted;
    py::list variables;
    for (const auto& v : results[i].variables) variables.append(v.column);
    r["variables"] = variables;
  }
  py::list labels, untuned;
  for (const auto& ws : problem.scenarios) labels.append(ws.label);
  for (std::size_t i = results.size(); i < problem.cascades.size(); ++i)
    untuned.append(cascade_name(problem.cascades[i]));
  out["source"] = source;
  out["scenarios"] = labels;
  out["interrupted"] = interrupted;
  out["stopped_by"] = !interrupted                 ? py::object(py::none())
                      : control.signal_seen.load() ? py::object(py::str("KeyboardInterrupt"))
                      : stopped_by_callback        ? py::object(py::str("callback"))
                                                   : py::object(py::none());
  out["untuned"] = untuned;
  return out;
}
#endif

#ifdef FORMTUNE_PYTHON_IDENTIFICATION
// ---------------------------------------------------------------------------
// identify, excite, logs

/// A log from a path, or from ("label", t, u_ref, w_ref, u, w) as checked by
/// the Python side (equal lengths, finite, t increasing).
IdentificationLog log_argument(const py::handle& item) {
  if (is_path(item)) return read_identification_log(path_text(item));
  const py::tuple t = py::reinterpret_borrow<py::tuple>(item);
  IdentificationLog log;
  log.source = t[0].cast<std::string>();
  log.t = t[1].cast<std::vector<double>>();
  log.u_ref = t[2].cast<std::vector<double>>();
  log.w_ref = t[3].cast<std::vector<double>>();
  log.u = t[4].cast<std::vector<double>>();
  log.w = t[5].cast<std::vector<double>>();
  return log;
}

py::dict channel_dict(const identification::ChannelFit& c) {
  py::dict d;
  d["nrmse"] = c.nrmse_pct ? py::object(py::float_(*c.nrmse_pct)) : py::object(py::none());
  d["rms"] = c.rms;
  d["mean"] = c.mean;
  d["max_abs"] = c.max_abs;
  d["outliers"] = c.outliers;
  return d;
}

/// Per log: the fit quality of that log alone and its measured and simulated series.
py::dict fit_series(const identification::FitQuality& q) {
  py::dict out;
  for (const auto& log : q.logs) {
    py::dict d;
    d["u_fit"] = channel_dict(log.u);
    d["w_fit"] = channel_dict(log.w);
    d["initial_state"] = py::make_tuple(log.initial_state(0), log.initial_state(1));
    d["t"] = to_array(log.t_s);
    d["u_ref"] = to_array(log.u_ref);
    d["w_ref"] = to_array(log.w_ref);
    d["u"] = to_array(log.u_measured);
    d["w"] = to_array(log.w_measured);
    d["u_sim"] = to_array(log.u_simulated);
    d["w_sim"] = to_array(log.w_simulated);
    out[py::str(log.source)] = d;
  }
  return out;
}

py::dict identify_py(const py::list& logs_arg, const py::list& validate_arg,
                     const std::string& method, const std::string& loss,
                     const py::object& loss_scale, const std::map<std::string, double>& fix,
                     const py::object& segment, const py::object& max_iterations,
                     const py::object& delay) {
  const std::string function = "formtune.identify";
  identification::IdentificationOptions options;
  if (method == "output-error")
    options.method = identification::Method::kOutputError;
  else if (method == "equation-error")
    options.method = identification::Method::kEquationError;
  else
    fail_argument(function, "method",
                  "expected output-error or equation-error, got '" + method + "'");
  if (loss == "none")
    options.loss = identification::Loss::kNone;
  else if (loss == "huber")
    options.loss = identification::Loss::kHuber;
  else if (loss == "cauchy")
    options.loss = identification::Loss::kCauchy;
  else
    fail_argument(function, "loss",
                  "expected None, 'none', 'huber' or 'cauchy', got '" + loss + "'");
  if (!loss_scale.is_none())
    options.loss_scale = positive_argument(loss_scale, function, "loss_scale");
  if (!segment.is_none())
    options.shooting_segment_s = positive_argument(segment, function, "segment");
  if (const auto n = whole_number_argument(max_iterations, function, "max_iterations"))
    options.max_iterations = *n;
  for (const auto& [name, value] : fix) {
    int index = -1;
    for (int i = 0; i < 6; ++i)
      if (name == kPhiNames[i]) index = i;
    if (index < 0) fail_argument(function, "fix." + name, "expected a parameter name phi1 .. phi6");
    if (!std::isfinite(value)) fail_argument(function, "fix." + name, "expected a finite number");
    if (index < 2 && !(value > 0.0))
      fail_argument(function, "fix." + name, "expected a number > 0 (" + name + " divides)");
    options.fixed[static_cast<std::size_t>(index)] = value;
  }
  if (py::isinstance<py::str>(delay)) {
    if (delay.cast<std::string>() != "auto")
      fail_argument(function, "delay",
                    "expected None, 'auto' or a number of seconds, got " + describe(delay));
    if (options.method == identification::Method::kEquationError)
      fail_argument(function, "delay",
                    "'auto' is estimated by output error only (use method='output-error' "
                    "or give the dead time in seconds)");
    options.estimate_delay = true;
  } else if (!delay.is_none()) {
    const double v = number_value(delay).value_or(-1.0);
    if (!(std::isfinite(v) && v >= 0.0 && v <= options.max_delay_s))
      fail_argument(function, "delay",
                    "expected None, 'auto' or a number of seconds in [0, " +
                        py::repr(py::float_(options.max_delay_s)).cast<std::string>() + "], got " +
                        describe(delay));
    options.delay_s = v;
  }
  std::vector<IdentificationLog> logs, validation;
  for (const auto& item : logs_arg) logs.push_back(log_argument(item));
  for (const auto& item : validate_arg) validation.push_back(log_argument(item));

  RunControl control;
  options.stop = &control.stop;
  FLAGS_minloglevel = google::GLOG_FATAL;  // Ceres logs through glog; the result says what matters
  const identification::IdentificationReport report =
      run_released(control, [&] { return identification::identify(logs, validation, options); });

  py::dict out = to_python(identification_json(report)).cast<py::dict>();
  out["robot_yaml"] = identified_robot_yaml(identified_robot_of(report));
  out["fit_series"] = fit_series(report.fit);
  out["validation_series"] =
      report.validation ? py::object(fit_series(*report.validation)) : py::object(py::none());
  out["stopped_by"] = control.signal_seen.load() ? py::object(py::str("KeyboardInterrupt"))
                                                 : py::object(py::none());
  return out;
}

void save_text_py(const std::string& path, const std::string& text) {
  write_file_atomically(path, text, "identified-robot file");
}

py::dict log_dict(const IdentificationLog& log) {
  py::dict d;
  d["t"] = to_array(log.t);
  d["u_ref"] = to_array(log.u_ref);
  d["w_ref"] = to_array(log.w_ref);
  d["u"] = to_array(log.u);
  d["w"] = to_array(log.w);
  return d;
}

py::dict read_log_py(const std::string& path) { return log_dict(read_identification_log(path)); }

void write_log_py(const std::string& path, const py::tuple& log,
                  const std::vector<std::string>& comments) {
  std::ostringstream text;
  write_identification_log(text, log_argument(log), comments);
  write_file_atomically(path, text.str(), "identification log");
}

py::dict excite_py(const std::vector<double>& phi_values, const std::string& signal,
                   const py::object& replay, const py::dict& numbers, const py::object& seed,
                   const std::vector<double>& initial) {
  identification::ExcitationOptions o;
  const std::optional<std::uint64_t> seed_value = whole_value(seed, 0, UINT64_MAX);
  if (!seed_value)
    fail_argument("formtune.excite", "seed",
                  "expected a whole number in [0, " + std::to_string(UINT64_MAX) + "], got " +
                      describe(seed));
  const bool is_replay = !replay.is_none();
  o.signal = is_replay           ? identification::Signal::kReplay
             : signal == "steps" ? identification::Signal::kSteps
             : signal == "chirp" ? identification::Signal::kChirp
             : signal == "prbs"
                 ? identification::Signal::kPrbs
                 : (fail_argument("formtune.excite", "signal",
                                  "expected 'steps', 'prbs' or 'chirp', got '" + signal + "'"),
                    identification::Signal::kPrbs);
  auto number = [&](const char* key, double fallback) {
    return numbers.contains(key) && !numbers[key].is_none() ? numbers[key].cast<double>()
                                                            : fallback;
  };
  o.duration_s = number("duration", is_replay ? 0.0 : 120.0);
  o.rate_hz = number("rate", o.rate_hz);
  o.u_max = number("u_max", o.u_max);
  o.w_max = number("w_max", o.w_max);
  o.hold_s = number("hold", o.hold_s);
  o.chirp_f0_hz = number("f0", o.chirp_f0_hz);
  o.chirp_f1_hz = number("f1", o.chirp_f1_hz);
  o.noise_u = number("noise_u", o.noise_u);
  o.noise_w = number("noise_w", o.noise_w);
  o.seed = *seed_value;
  o.initial = Velocity(initial.at(0), initial.at(1));
  Phi phi;
  for (int i = 0; i < 6; ++i) phi[i] = phi_values.at(static_cast<std::size_t>(i));
  if (!(phi[0] > 0.0) || !(phi[1] > 0.0) || !phi.allFinite())
    fail_argument("formtune.excite", "phi", "expected 6 finite numbers with phi1 > 0 and phi2 > 0");
  const CommandLog commands =
      is_replay ? read_command_log(path_text(replay)) : identification::make_commands(o);
  const IdentificationLog log = identification::excite(phi, commands, o);
  return log_dict(log);
}

std::vector<double> robot_phi_py(const std::string& path) {
  const Phi phi = read_identified_robot(path).phi;
  return std::vector<double>(phi.data(), phi.data() + 6);
}
#endif

std::vector<double> scenario_phi_py(const py::object& scenario) {
  std::string source;
  const Scenario s = scenario_argument(scenario, std::nullopt, "formtune.excite", source);
  return std::vector<double>(s.robot.phi.data(), s.robot.phi.data() + 6);
}

std::vector<double> phi_set_py(const std::string& name) {
  Phi phi;
  if (name == "paper")
    phi = phi_sets::paper();
  else if (name == "pioneer3dx-laser")
    phi = phi_sets::pioneer3dx_laser();
  else if (name == "pioneer3dx")
    phi = phi_sets::pioneer3dx();
  else if (name == "pioneer2-pc")
    phi = phi_sets::pioneer2_pc();
  else
    fail_argument(
        "formtune.excite", "phi",
        "expected 6 numbers or one of paper, pioneer3dx-laser, pioneer3dx, pioneer2-pc, got '" +
            name + "'");
  return std::vector<double>(phi.data(), phi.data() + 6);
}

}  // namespace
}  // namespace formtune::python

PYBIND11_MODULE(_formtune, m) {
  using namespace formtune::python;
  m.doc() = "The compiled half of the formtune package: use `import formtune` (docs/python.md).";
  py::register_exception<formtune::InputError>(m, "InputError", PyExc_ValueError).attr("__doc__") =
      "Bad input (a ValueError): the message is one line \"file: key.path: expected ..., got ...\" "
      "(\"<dict>\" for a dict argument, \"formtune.<function>: <argument>: ...\" for a bad "
      "argument).";
  py::register_exception<formtune::RunFailure>(m, "RunFailure", PyExc_RuntimeError)
      .attr("__doc__") =
      "A run that failed in a way that is not a result's status (a RuntimeError), e.g. an output "
      "file "
      "that cannot be written; the message names the file.";

  m.def("simulate", &simulate_py, py::arg("scenario"), py::arg("controller") = py::none(),
        py::arg("trace") = false, py::arg("trace_interval") = 0.1);
  m.def("scenario_dict", &scenario_dict_py, py::arg("scenario"));
  m.def("scenario_phi", &scenario_phi_py, py::arg("scenario"));
  m.def("phi_set", &phi_set_py, py::arg("name"));
  m.def("presets", [] {
    std::vector<std::string> names;
    for (const auto& p : formtune::scenario_presets()) names.emplace_back(p.name);
    return names;
  });
  m.def("cascades", [] {
    std::vector<std::string> names;
    for (auto n : formtune::kCascadeNames) names.emplace_back(n);
    return names;
  });
#ifdef FORMTUNE_PYTHON_TUNING
  m.def("tune", &tune_py, py::arg("problem"), py::arg("threads") = py::none(),
        py::arg("max_evaluations") = py::none(), py::arg("callback") = py::none());
#endif
#ifdef FORMTUNE_PYTHON_SAMPLED
  bind_sampled(m);
#endif
#ifdef FORMTUNE_PYTHON_IDENTIFICATION
  m.def("identify", &identify_py, py::arg("logs"), py::arg("validate"), py::arg("method"),
        py::arg("loss"), py::arg("loss_scale"), py::arg("fix"), py::arg("segment"),
        py::arg("max_iterations"), py::arg("delay"));
  m.def("excite", &excite_py, py::arg("phi"), py::arg("signal"), py::arg("replay"),
        py::arg("numbers"), py::arg("seed"), py::arg("initial"));
  m.def("robot_phi", &robot_phi_py, py::arg("path"));
  m.def("read_log", &read_log_py, py::arg("path"));
  m.def("write_log", &write_log_py, py::arg("path"), py::arg("log"), py::arg("comments"));
  m.def("save_text", &save_text_py, py::arg("path"), py::arg("text"));
#endif
}
