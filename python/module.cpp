// formtune._formtune: the compiled half of `import formtune` (docs/python.md).
//
// Each function takes what the program takes (a path, a preset name, or a
// dict converted to the YAML document a file would hold, convert.hpp), runs
// the same library code as the program with the GIL released and Ctrl-C
// watched (run_control.hpp), and returns the library's result. The Python
// package (formtune/__init__.py) wraps them in documented result classes.
//
// The parts: simulate.cpp (simulate, scenario_dict), tune.cpp (tune),
// identify.cpp (identify, excite, logs), sampled.cpp (SampledController,
// SampledPlant); this file registers them and the names shared by all.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "arguments.hpp"
#include "bindings.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/models/presets.hpp"
#include "formtune/simulation/scenario.hpp"
#include "formtune/version.hpp"

namespace py = pybind11;

namespace formtune::python {
namespace {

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
  // project(VERSION) of CMakeLists.txt, the one place the version is written.
  m.attr("__version__") = FORMTUNE_VERSION;
  py::register_exception<formtune::InputError>(m, "InputError", PyExc_ValueError).attr("__doc__") =
      "Bad input (a ValueError): the message is one line \"file: key.path: expected ..., got ...\" "
      "(\"<dict>\" for a dict argument, \"formtune.<function>: <argument>: ...\" for a bad "
      "argument).";
  py::register_exception<formtune::RunFailure>(m, "RunFailure", PyExc_RuntimeError)
      .attr("__doc__") =
      "A run that failed in a way that is not a result's status (a RuntimeError), e.g. an output "
      "file "
      "that cannot be written; the message names the file.";

  bind_simulate(m);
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
  bind_tune(m);
#endif
#ifdef FORMTUNE_PYTHON_SAMPLED
  bind_sampled(m);
#endif
#ifdef FORMTUNE_PYTHON_IDENTIFICATION
  bind_identify(m);
#endif
}
