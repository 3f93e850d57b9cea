// formtune.tune: NLopt gain tuning of a tuning file or dict, with the GIL
// released, a per-evaluation callback and Ctrl-C keeping the best so far.
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "arguments.hpp"
#include "arrays.hpp"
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

/// One formtune.tune call: the problem as read (its scenario labels, and the
/// JSON writer's input) and the library's results, one per cascade tuned.
struct TuningRun {
  tuning::TuningProblem problem;
  std::vector<tuning::TuningResult> results;
  std::string source;
  std::optional<std::string> stopped_by;  ///< "callback" or "KeyboardInterrupt"

  bool interrupted() const {
    return std::any_of(results.begin(), results.end(), [](const tuning::TuningResult& r) {
      return r.status == tuning::TuningStatus::kInterrupted;
    });
  }
};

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
  d["ok"] = e.ok();
  d["failure"] = e.ok() ? py::object(py::none()) : py::object(py::str(status_name(e.status)));
  d["failure_message"] = e.ok() ? py::object(py::none()) : py::object(py::str(e.message));
  d["best_cost"] =
      std::isfinite(rec.best_cost) ? py::object(py::float_(rec.best_cost)) : py::object(py::none());
  d["max_evaluations"] = rec.max_evaluations;
  d["elapsed_s"] = rec.elapsed_s;
  d["steps"] = e.steps;
  return d;
}

TuningRun tune_py(const py::object& problem_arg, const py::object& threads,
                  const py::object& max_evaluations, const py::object& callback) {
  const std::string function = "formtune.tune";
  std::string source;
  tuning::TuningProblem problem;
  if (is_path(problem_arg)) {
    source = path_text(problem_arg, "formtune.tune", "problem");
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
  TuningRun run;
  run.results = run_released(control, [&] { return tuning::tune(problem, options); });
  const bool interrupted = run.interrupted();
  if (interrupted && control.signal_seen.load())
    run.stopped_by = "KeyboardInterrupt";
  else if (interrupted && stopped_by_callback)
    run.stopped_by = "callback";
  run.problem = std::move(problem);
  run.source = source;
  return run;
}

/// The `tune --json` object of the run, each result without "history" (the
/// module writes none).
nlohmann::json run_json(const TuningRun& run) {
  nlohmann::json j = tuning_json(run.problem, run.results, "");
  for (auto& r : j["results"]) r.erase("history");
  return j;
}

/// The tuned values of the best point by gain: a number (a shared gain) or
/// a list (per component), as `tune --json` writes them; {} if none was found.
py::dict tuned_gains(const tuning::TuningResult& r) {
  py::dict gains;
  if (!r.found) return gains;
  for (const auto& g : r.gains) {
    py::list values;
    for (std::size_t i = 0; i < r.variables.size(); ++i)
      if (r.variables[i].gain == g.name) values.append(r.best_values(static_cast<Eigen::Index>(i)));
    gains[py::str(g.name)] =
        !g.per_component && values.size() == 1 ? py::object(values[0]) : py::object(values);
  }
  return gains;
}

/// The library's tuning structs as read-only classes.
void bind_tuning_results(py::module_& m) {
  using tuning::Evaluation;
  using tuning::ScenarioCost;
  using tuning::StageReport;
  using tuning::TuningResult;
  py::class_<StageReport>(m, "StageReport", "tuning::StageReport: one NLopt stage of a tuning.")
      .def_readonly("algorithm", &StageReport::algorithm, "The NLopt name, e.g. \"LN_BOBYQA\".")
      .def_readonly("stage", &StageReport::stage, "1-based place in the chain.")
      .def_readonly("start", &StageReport::start, "0, or k for a multistart stage's k-th start.")
      .def_readonly("status", &StageReport::status, "NLopt's result, lower case, or interrupted.")
      .def_readonly("evaluations", &StageReport::evaluations, "Simulated gain vectors.")
      .def_readonly("best_cost", &StageReport::best_cost,
                    "Best cost after the stage (inf or nan if none).");
  py::class_<ScenarioCost>(m, "ScenarioCost",
                           "tuning::ScenarioCost: one scenario's part of an evaluation.")
      .def_readonly("cost", &ScenarioCost::cost, "Weighted ISE and effort, before the weight.")
      .def_property_readonly(
          "ise", [](const ScenarioCost& c) { return vector_array(c.ise); },
          "ISE per component d1 … theta (the nominal plant's, or the mean over the plants).")
      .def_readonly("effort", &ScenarioCost::effort, "∫ |U_ref|² dt.");
  py::class_<Evaluation>(m, "Evaluation", "tuning::Evaluation: the cost of one gain vector.")
      .def_property_readonly(
          "status", [](const Evaluation& e) { return std::string(status_name(e.status)); },
          "\"ok\", \"interrupted\" or the first failing simulation's status.")
      .def_readonly("message", &Evaluation::message, "Empty when ok; else why not.")
      .def_property_readonly("ok", &Evaluation::ok,
                             "Every simulation succeeded with a finite cost.")
      .def_property_readonly(
          "interrupted",
          [](const Evaluation& e) { return e.status == SimulationStatus::kInterrupted; },
          "status == \"interrupted\": the value means nothing.")
      .def_readonly("cost", &Evaluation::cost, "C(g), or the penalty when not ok.")
      .def_property_readonly(
          "failure",
          [](const Evaluation& e) {
            const bool failed = !e.ok() && e.status != SimulationStatus::kInterrupted;
            return failed ? py::object(py::str(status_name(e.status))) : py::object(py::none());
          },
          "The first failing simulation's status, or None (status without ok and interrupted).")
      .def_readonly("failure_message", &Evaluation::message, "Why it failed (message).")
      .def_readonly("scenarios", &Evaluation::scenarios, "Per scenario, a ScenarioCost (if ok).")
      .def_readonly("steps", &Evaluation::steps, "Integrator steps over the simulations.");
  py::class_<TuningResult>(m, "TuningResult",
                           "tuning::TuningResult: the tuning of one cascade; "
                           "formtune.CascadeTuning reads it.")
      .def_readonly("controller", &TuningResult::controller, "The cascade.")
      .def_property_readonly(
          "status", [](const TuningResult& r) { return std::string(status_name(r.status)); },
          "ok, interrupted, failed or nothing to tune.")
      .def_readonly("message", &TuningResult::message, "Empty when ok; else what happened.")
      .def_readonly("found", &TuningResult::found, "Some point of the space succeeded.")
      .def_property_readonly("gains", &tuned_gains,
                             "The tuned gains: name -> float (shared) or list (per component).")
      .def_property_readonly(
          "variables",
          [](const TuningResult& r) {
            std::vector<std::string> names;
            for (const auto& v : r.variables) names.push_back(v.column);
            return names;
          },
          "The tuned values' names (\"k1\", \"kV_u\", …).")
      .def_readonly("initial", &TuningResult::initial, "The Evaluation of the scenarios' gains.")
      .def_readonly("best", &TuningResult::best, "The Evaluation of the tuned gains (if found).")
      .def_readonly("evaluations", &TuningResult::evaluations, "Simulated gain vectors.")
      .def_readonly("max_evaluations", &TuningResult::max_evaluations, "The budget.")
      .def_property_readonly(
          "failures",
          [](const TuningResult& r) {
            py::dict d;
            for (std::size_t k = 0; k < tuning::kFailureReasons.size(); ++k)
              d[py::str(status_name(tuning::kFailureReasons[k]))] = r.failures[k];
            return d;
          },
          "Failed evaluations by failure kind.")
      .def_readonly("stages", &TuningResult::stages, "The StageReport of every stage.")
      .def_property_readonly(
          "interrupted",
          [](const TuningResult& r) { return r.status == tuning::TuningStatus::kInterrupted; },
          "status == \"interrupted\": stopped before the end.")
      .def_readonly("seconds", &TuningResult::seconds, "Wall time [s].");
  py::class_<TuningRun>(m, "TuningRun",
                        "One formtune.tune call: the problem's scenario labels and the "
                        "library's results; formtune.TuningResult reads it.")
      .def_property_readonly(
          "results", [](const TuningRun& r) -> const auto& { return r.results; },
          py::return_value_policy::reference_internal, "One TuningResult per cascade tuned.")
      .def_property_readonly(
          "scenarios",
          [](const TuningRun& r) {
            std::vector<std::string> labels;
            for (const auto& ws : r.problem.scenarios) labels.push_back(ws.label);
            return labels;
          },
          "The scenario labels, in the problem's order.")
      .def_property_readonly(
          "ranking", [](const TuningRun& r) { return tuning::ranking(r.results); },
          "Controller names by tuned cost, best first.")
      .def_property_readonly(
          "untuned",
          [](const TuningRun& r) {
            std::vector<std::string> names;
            for (std::size_t i = r.results.size(); i < r.problem.cascades.size(); ++i)
              names.emplace_back(cascade_name(r.problem.cascades[i]));
            return names;
          },
          "The cascades not reached because the run was stopped.")
      .def_property_readonly("interrupted", &TuningRun::interrupted, "Some cascade was stopped.")
      .def_readonly("stopped_by", &TuningRun::stopped_by,
                    "None, \"callback\" or \"KeyboardInterrupt\".")
      .def_readonly("source", &TuningRun::source, "The tuning file, or \"<dict>\".")
      .def(
          "to_json", [](const TuningRun& r) { return to_python(run_json(r)); },
          "The object `formtune tune --json` prints, without \"history\" "
          "(formats/tuning_json.hpp).")
      .def(
          "result_json",
          [](const TuningRun& r, std::size_t index) {
            return to_python(run_json(r).at("results").at(index));
          },
          py::arg("index"), "The index-th entry of to_json()[\"results\"].");
}

}  // namespace

void bind_tune(py::module_& m) {
  bind_tuning_results(m);
  m.def("tune", &tune_py, py::arg("problem"), py::arg("threads") = py::none(),
        py::arg("max_evaluations") = py::none(), py::arg("callback") = py::none());
}

}  // namespace formtune::python
