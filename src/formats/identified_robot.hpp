// Writing the identified-robot file (docs/formats.md §5) that `formtune
// identify --out` produces; the struct and its one reader are
// formtune/formats/identified_robot_file.hpp (scenarios read the file too).
#pragma once

#include <string>

#include "formtune/formats/identified_robot_file.hpp"

namespace formtune {

/// Writes the file (numbers round-trip exactly). Throws InputError if it cannot be
/// written.
void write_identified_robot(const std::string& path, const IdentifiedRobot& robot);

/// The file's text, as write_identified_robot writes it.
std::string identified_robot_yaml(const IdentifiedRobot& robot);

}  // namespace formtune
