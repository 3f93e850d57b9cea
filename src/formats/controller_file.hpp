// The controller file (docs/formats.md §6): one cascade with every gain, the
// point-of-interest distance a, the compensators' model phi_model, the
// optional command saturation and the optional sample time, as
// `formtune tune --out FILE` writes it and a robot-side program, a scenario
// (`controller: {from: FILE}`) or `formtune simulate --controller-file FILE`
// reads it:
//
//   # formtune controller file (docs/formats.md §6) ...
//   cascade: pd-smcv
//   sample_time: 0.1                        # optional: absent for a continuous-mode controller
//   a: 0.2
//   phi_model: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]   # or {from: robot.yaml}
//   saturation: {u_max: 0.75, w_max: 1.745}  # optional: absent = no saturation
//   anti_windup: none                       # optional: none (default) or conditional
//   gains:
//     k1: [1, 1, 2, 5, 1, 1]
//     ...
//     switch: sigmoid
//
// Also the reader of the identified-robot file's `phi` for the scenario's
// `robot.phi: {from: FILE}` (the rest of that file is identification's).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "formtune/controllers/cascade.hpp"
#include "formtune/formats/yaml_reader.hpp"

namespace formtune {

struct ControllerFile {
  CascadeConfig config;                 ///< cascade, gains, a, phi_model, saturation, anti_windup
  std::optional<double> sample_time_s;  ///< absent: a continuous-mode controller
};

/// Reads a controller file. Throws InputError "FILE: key: expected …, got …"
/// for an unreadable file, bad YAML, an unknown or missing key (every gain
/// the cascade reads is required), a wrong type or length, or a value out of
/// range. `phi_model: {from: robot.yaml}` is read relative to the file.
ControllerFile load_controller_file(const std::string& path);

/// The file's text: numbers in the shortest form that reads back to the
/// same double, `comment` (one or more lines, without '#') at the top.
std::string controller_file_yaml(const ControllerFile& file, const std::string& comment = {});

/// Writes the file through a temporary file beside it, renamed into place
/// (io::write_file_atomically: InputError or RunFailure if it cannot).
void write_controller_file(const std::string& path, const ControllerFile& file,
                           const std::string& comment = {});

/// The `phi` of an identified-robot file (the file `formtune identify --out`
/// writes, docs/formats.md §5): a mapping whose `phi` is 6 numbers with
/// phi1, phi2 > 0. With `delay_s` non-null it also reads the file's command
/// dead time (`delay_s`, a number >= 0; absent: nullopt). Other keys are not
/// read here.
Phi read_robot_file_phi(const std::string& path, std::optional<double>* delay_s = nullptr);

/// A parameter vector given as 6 numbers or as {from: ROBOT_FILE} (a path
/// relative to base_dir): the strict form of `robot.phi`, `robot.phi_model`
/// and a controller file's `phi_model`. With `delay_s` non-null, the robot
/// file's dead time (nullopt for 6 numbers or a file without delay_s).
Phi read_phi_or_robot_file(const YamlReader& reader, const YAML::Node& node, const std::string& key,
                           const std::filesystem::path& base_dir,
                           std::optional<double>* delay_s = nullptr);

/// `path` taken relative to the directory base_dir, unless it is absolute or
/// base_dir is empty (then as given: relative to the working directory).
std::string path_beside(const std::string& path, const std::filesystem::path& base_dir);

}  // namespace formtune
