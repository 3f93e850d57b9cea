// Scenario presets shipped under models/presets/ and compiled into the program
// (docs/model.md §7: resolvable by name wherever a scenario is taken).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace formtune {

struct PresetText {
  std::string_view name;  ///< e.g. "paper-exp1" (the file name without .yaml)
  std::string_view yaml;  ///< the file's text, as committed
};

/// All presets, sorted by name.
const std::vector<PresetText>& scenario_presets();

/// The preset's YAML text, or nullptr if there is no preset of that name.
const PresetText* find_scenario_preset(std::string_view name);

}  // namespace formtune
