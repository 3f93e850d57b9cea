// Declarations shared by the binding's translation units.
#pragma once

#include <pybind11/pybind11.h>

#include <optional>
#include <string>

#include "convert.hpp"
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

/// Adds SampledController and SampledPlant to the module (sampled.cpp).
void bind_sampled(pybind11::module_& m);

}  // namespace formtune::python
