#include "formtune/tuning/identification/identified_robot.hpp"

#include <yaml-cpp/yaml.h>

#include "formtune/io/atomic_file.hpp"
#include "formtune/io/yaml_reader.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "formtune/models/errors.hpp"

namespace formtune {
namespace {

/// The strict reader of every YAML format (io/yaml_reader.hpp) with this
/// file's lists of numbers.
class Reader : public YamlReader {
 public:
  using YamlReader::YamlReader;

  std::optional<double> number_or_null(const YAML::Node& n, const std::string& key) const {
    if (n.IsNull()) return std::nullopt;
    return number(n, key);
  }

  YAML::Node list(const YAML::Node& n, const std::string& key, std::size_t size) const {
    if (!n.IsSequence() || n.size() != size)
      fail(key, "expected a list of " + std::to_string(size) + " numbers, got " + describe_node(n));
    return n;
  }

  std::vector<std::string> names(const YAML::Node& n, const std::string& key) const {
    std::vector<std::string> out;
    if (!n) return out;
    if (!n.IsSequence()) fail(key, "expected a list of names, got " + describe_node(n));
    for (std::size_t i = 0; i < n.size(); ++i) out.push_back(string(n[i], index_path(key, i)));
    return out;
  }
};

int phi_index(const std::string& name) {
  for (int i = 0; i < 6; ++i)
    if (name == kPhiNames[i]) return i;
  return -1;
}

}  // namespace

IdentifiedRobot read_identified_robot(const std::string& path) {
  const Reader r(path);
  const YAML::Node root = load_yaml_file(path);  // bounded, strict (duplicate keys, one document)
  if (!root.IsMap()) r.fail("", "expected a mapping with phi, std_error, covariance, got " + describe_node(root));
  r.expect_map(root, "", {"phi", "std_error", "covariance", "unidentifiable", "fixed", "delay_s", "source"});
  IdentifiedRobot robot;
  if (!root["phi"]) r.fail("phi", "missing (expected a list of 6 numbers)");
  const YAML::Node phi = r.list(root["phi"], "phi", 6);
  for (int i = 0; i < 6; ++i) robot.phi[i] = r.number(phi[i], "phi[" + std::to_string(i) + "]");
  if (!(robot.phi[0] > 0.0)) r.fail("phi[0]", "phi1 must be > 0");
  if (!(robot.phi[1] > 0.0)) r.fail("phi[1]", "phi2 must be > 0");
  if (!root["std_error"]) r.fail("std_error", "missing (expected a list of 6 numbers or nulls)");
  const YAML::Node se = r.list(root["std_error"], "std_error", 6);
  for (int i = 0; i < 6; ++i) {
    robot.std_error[i] = r.number_or_null(se[i], "std_error[" + std::to_string(i) + "]");
    if (robot.std_error[i] && *robot.std_error[i] < 0.0)
      r.fail("std_error[" + std::to_string(i) + "]", "must be >= 0");
  }
  if (!root["covariance"]) r.fail("covariance", "missing (expected 6 lists of 6 numbers)");
  const YAML::Node cov = r.list(root["covariance"], "covariance", 6);
  for (int i = 0; i < 6; ++i) {
    const std::string row = "covariance[" + std::to_string(i) + "]";
    const YAML::Node c = r.list(cov[i], row, 6);
    for (int j = 0; j < 6; ++j) robot.covariance(i, j) = r.number(c[j], row + "[" + std::to_string(j) + "]");
  }
  for (int i = 0; i < 6; ++i) {
    if (robot.covariance(i, i) < 0.0)
      r.fail("covariance[" + std::to_string(i) + "][" + std::to_string(i) + "]", "a variance must be >= 0");
    for (int j = 0; j < i; ++j) {
      const double a = robot.covariance(i, j), b = robot.covariance(j, i);
      if (std::abs(a - b) > 1e-9 * std::max({1e-300, std::abs(a), std::abs(b)}))
        r.fail("covariance", "must be symmetric (entries [" + std::to_string(i) + "][" +
                                 std::to_string(j) + "] and [" + std::to_string(j) + "][" +
                                 std::to_string(i) + "] differ)");
    }
  }
  if (root["delay_s"]) {
    robot.delay_s = r.number(root["delay_s"], "delay_s");
    if (*robot.delay_s < 0.0) r.fail("delay_s", "expected a dead time >= 0 s, got " + describe_node(root["delay_s"]));
  }
  robot.unidentifiable = r.names(root["unidentifiable"], "unidentifiable");
  robot.fixed = r.names(root["fixed"], "fixed");
  for (const auto* list : {&robot.unidentifiable, &robot.fixed})
    for (const auto& n : *list)
      if (phi_index(n) < 0) r.fail(list == &robot.fixed ? "fixed" : "unidentifiable",
                                   "expected names phi1 .. phi6, got '" + io::one_line(n, 60) + "'");
  if (const YAML::Node src = root["source"]) {
    r.expect_map(src, "source", {"files", "method", "samples", "loss"});
    robot.files = r.names(src["files"], "source.files");
    for (const char* key : {"method", "loss"}) {
      const YAML::Node v = src[key];
      if (!v) continue;
      (std::string(key) == "method" ? robot.method : robot.loss) = r.string(v, std::string("source.") + key);
    }
    if (src["samples"]) {
      const double s = r.number(src["samples"], "source.samples");
      if (s < 0 || s != std::floor(s)) r.fail("source.samples", "expected a whole number >= 0");
      robot.samples = static_cast<std::size_t>(s);
    }
  }
  return robot;
}

std::string identified_robot_yaml(const IdentifiedRobot& robot) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("formtune identify: dynamic parameters phi of docs/model.md §1 (phi1, phi2 [s]; phi3 "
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
