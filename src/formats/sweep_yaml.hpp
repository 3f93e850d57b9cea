// The sweep file of `formtune sweep` (docs/cluster.md), read as
// strictly as a scenario file (InputError: file, key path, expectation):
//
//   scenario: paper-exp1               # preset or path (relative to this file)
//   controllers:                       # cascade names, or {controller, gains}
//     - pd-smcv
//     - {controller: smc-smcv, gains: {kV: 2}}
//   perturbation:                      # exactly one of:
//     disturbance_factor: {from: 1, to: 20, points: 20, time: 50}
//     phi_spread: {spread: 0.2, samples: 16, seed: 1}
//   threads: 2                         # default: all hardware threads
//
// `time` defaults to the scenario's disturbance time (0 without one).
// (Compiled into formtune_tuning_formats.)
#pragma once

#include <filesystem>
#include <string>

#include "formtune/formats/yaml_reader.hpp"
#include "formtune/tuning/gains/sweep.hpp"

namespace formtune {

tuning::SweepProblem load_sweep_file(const std::string& path);

tuning::SweepProblem parse_sweep(const YAML::Node& root, const YamlReader& reader,
                                 const std::filesystem::path& base_dir);

}  // namespace formtune
