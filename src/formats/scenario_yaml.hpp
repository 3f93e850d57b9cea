// The scenario file (docs/formats.md §1) and the presets of docs/model.md §7, read strictly:
// unknown keys, missing required keys, wrong types, wrong lengths, non-finite
// numbers and out-of-range values are InputErrors naming file, key and rule.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "formtune/formats/yaml_reader.hpp"
#include "formtune/simulation/scenario.hpp"

namespace formtune {

/// What the program's options change in a scenario before it is validated.
struct ScenarioOverrides {
  /// Replaces controller.name (--controller).
  std::optional<std::string> controller_name;
  /// Replaces the `controller` key by {from: FILE} (--controller-file); the
  /// path is taken as given (relative to the working directory).
  std::optional<std::string> controller_file;
};

/// Reads a scenario from a file path or a preset name (a file of that name
/// wins over a preset). `controller_override` replaces controller.name
/// (the --controller option) before the whole scenario is validated.
/// Paths in `from:` keys are relative to the scenario file's directory.
Scenario load_scenario(const std::string& path_or_preset,
                       const std::optional<std::string>& controller_override = std::nullopt);
Scenario load_scenario(const std::string& path_or_preset, const ScenarioOverrides& overrides);

/// Parses a scenario document; `reader` carries the file label for messages,
/// `base_dir` is where the paths of its `from:` keys start (empty: the
/// working directory).
Scenario parse_scenario(const YAML::Node& root, const YamlReader& reader,
                        const std::optional<std::string>& controller_override = std::nullopt);
Scenario parse_scenario(const YAML::Node& root, const YamlReader& reader,
                        const ScenarioOverrides& overrides, const std::filesystem::path& base_dir);

/// Reads a `controller.gains` mapping onto `gains` (keys absent keep their value).
void parse_gains(const YAML::Node& node, const std::string& path, const YamlReader& reader,
                 Gains& gains);

/// A cascade name, or an InputError listing the six.
CascadeKind parse_cascade(const std::string& name, const std::string& path,
                          const YamlReader& reader);

/// Where a scenario that a tuning or sweep file names is read from: `name`
/// relative to `base_dir` when such a file exists, else `name` itself (a
/// path from the working directory, or a preset). Neither: an InputError at
/// `key` listing the presets (docs/formats.md §2, §3).
std::string resolve_scenario_reference(const YamlReader& reader, const std::string& name,
                                       const std::filesystem::path& base_dir,
                                       const std::string& key);

/// The label used in messages for a scenario source ("paper-exp1 (preset)" or the path).
std::string scenario_label(const std::string& path_or_preset);

}  // namespace formtune
