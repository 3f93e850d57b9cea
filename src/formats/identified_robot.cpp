#include "formtune/formats/identified_robot.hpp"

#include <yaml-cpp/yaml.h>

#include "formtune/formats/atomic_file.hpp"

namespace formtune {

std::string identified_robot_yaml(const IdentifiedRobot& robot) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment(
             "formtune identify: dynamic parameters phi of docs/model.md §1 (phi1, phi2 [s]; phi3 "
             "[s m/rad^2]; phi4, phi6 [-]; phi5 [s/m]) with standard errors and covariance")
      << YAML::Newline;
  out << YAML::BeginMap;
  out << YAML::Key << "phi" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 6; ++i) out << robot.phi[i];
  out << YAML::EndSeq;
  out << YAML::Key << "std_error" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 6; ++i) {
    if (robot.std_error[i])
      out << *robot.std_error[i];
    else
      out << YAML::Null;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "covariance" << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < 6; ++i) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int j = 0; j < 6; ++j) out << robot.covariance(i, j);
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "unidentifiable" << YAML::Value << YAML::Flow << robot.unidentifiable;
  out << YAML::Key << "fixed" << YAML::Value << YAML::Flow << robot.fixed;
  if (robot.delay_s) out << YAML::Key << "delay_s" << YAML::Value << *robot.delay_s;
  out << YAML::Key << "source" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "files" << YAML::Value << YAML::Flow << robot.files;
  out << YAML::Key << "method" << YAML::Value << robot.method;
  out << YAML::Key << "loss" << YAML::Value << robot.loss;
  out << YAML::Key << "samples" << YAML::Value << robot.samples;
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void write_identified_robot(const std::string& path, const IdentifiedRobot& robot) {
  io::write_file_atomically(path, "identified-robot file",
                            [&](std::ostream& f) { f << identified_robot_yaml(robot); });
}

}  // namespace formtune
