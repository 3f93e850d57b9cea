// The tuning file of `formtune tune` (docs/tuning.md), read as
// strictly as a scenario file: unknown keys, missing required keys, wrong
// types and out-of-range values are InputErrors naming the file, the key path
// and what was expected, e.g.
//   pd.yaml: tune.k1.upper: expected a number > lower (0.1), got '0.05'
// Scenario paths are relative to the tuning file; preset names resolve by name;
// a scenario may also be written inline (a mapping under `scenario:`).
// (Compiled into formtune_tuning_formats.)
#pragma once

#include <filesystem>
#include <string>

#include "formtune/formats/yaml_reader.hpp"
#include "formtune/tuning/gains/tuning_problem.hpp"

namespace formtune {

tuning::TuningProblem load_tuning_file(const std::string& path);

/// Parses a tuning document; `base_dir` resolves relative scenario and
/// `robust.from` paths.
tuning::TuningProblem parse_tuning(const YAML::Node& root, const YamlReader& reader,
                                   const std::filesystem::path& base_dir);

/// Reads phi and covariance from an identified-robot file (`formtune
/// identify`, read_identified_robot); a file without a covariance is refused.
tuning::PhiDistribution load_phi_distribution(const std::string& path);

}  // namespace formtune
