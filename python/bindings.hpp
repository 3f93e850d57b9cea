// Declarations shared by the binding's translation units: each adds its part
// of the module formtune._formtune (module.cpp registers them in order).
#pragma once

#include <pybind11/pybind11.h>

#include <optional>
#include <string>

#include "formtune/simulation/scenario.hpp"

namespace formtune::python {

/// A scenario from a path, a preset name or a dict, validated as the program
/// validates a file; `function` names the caller in argument messages and
/// `source` receives the scenario's label.
Scenario scenario_argument(const pybind11::handle& scenario,
                           const std::optional<std::string>& controller,
                           const std::string& function, std::string& source);

/// A `controller` argument: None, or a cascade name (anything else becomes
/// its repr, which scenario_argument refuses with the program's message).
std::optional<std::string> controller_argument(const pybind11::handle& value);

/// simulate, scenario_dict and the simulation result's classes (simulate.cpp).
void bind_simulate(pybind11::module_& m);
/// tune and the tuning result's classes (tune.cpp).
void bind_tune(pybind11::module_& m);
/// identify, excite, read_log, write_log and the identification report's
/// classes (identify.cpp).
void bind_identify(pybind11::module_& m);
/// SampledController and SampledPlant (sampled.cpp).
void bind_sampled(pybind11::module_& m);

}  // namespace formtune::python
