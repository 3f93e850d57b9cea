// formtune.tune: NLopt gain tuning of a tuning file or dict, with the GIL
// released, a per-evaluation callback and Ctrl-C keeping the best so far.
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <cmath>

#include "arguments.hpp"
#include "bindings.hpp"
#include "convert.hpp"
#include "formtune/formats/tuning_json.hpp"
#include "formtune/formats/tuning_yaml.hpp"
#include "formtune/formats/yaml_reader.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/tuning/gains/tuner.hpp"
#include "run_control.hpp"

namespace py = pybind11;

namespace formtune::python {
namespace {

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

}  // namespace

void bind_tune(py::module_& m) {
  m.def("tune", &tune_py, py::arg("problem"), py::arg("threads") = py::none(),
        py::arg("max_evaluations") = py::none(), py::arg("callback") = py::none());
}

}  // namespace formtune::python
