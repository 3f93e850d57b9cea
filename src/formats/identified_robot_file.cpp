#include "formtune/formats/identified_robot_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/yaml_reader.hpp"
#include "formtune/models/errors.hpp"

namespace formtune {
namespace {

/// The strict reader of every YAML format (formats/yaml_reader.hpp) with this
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
  if (!root.IsMap())
    r.fail("",
           "expected an identified-robot file (a mapping with phi), got " + describe_node(root));
  r.expect_map(root, "",
               {"phi", "std_error", "covariance", "unidentifiable", "fixed", "delay_s", "source"});
  IdentifiedRobot robot;
  const YAML::Node phi = r.required(root, "", "phi");
  robot.phi = r.numbers(phi, "phi", 6);
  if (!(robot.phi[0] > 0.0)) r.fail("phi", "expected phi1 > 0, got " + describe_node(phi[0]));
  if (!(robot.phi[1] > 0.0)) r.fail("phi", "expected phi2 > 0, got " + describe_node(phi[1]));
  if (const YAML::Node se_node = root["std_error"]) {
    const YAML::Node se = r.list(se_node, "std_error", 6);
    for (int i = 0; i < 6; ++i) {
      const std::string key = index_path("std_error", i);
      robot.std_error[i] = r.number_or_null(se[i], key);
      if (robot.std_error[i] && *robot.std_error[i] < 0.0)
        r.fail(key, "expected a standard error >= 0 or null, got " + describe_node(se[i]));
    }
  }
  if (const YAML::Node cov_node = root["covariance"]) {
    if (!cov_node.IsSequence() || cov_node.size() != 6)
      r.fail("covariance", "expected 6 lists of 6 numbers, got " + describe_node(cov_node));
    for (int i = 0; i < 6; ++i)
      robot.covariance.row(i) = r.numbers(cov_node[i], index_path("covariance", i), 6).transpose();
    robot.has_covariance = true;
  }
  for (int i = 0; i < 6; ++i) {
    if (robot.covariance(i, i) < 0.0)
      r.fail("covariance[" + std::to_string(i) + "][" + std::to_string(i) + "]",
             "expected a variance >= 0, got " + describe_node(root["covariance"][i][i]));
    for (int j = 0; j < i; ++j) {
      const double a = robot.covariance(i, j), b = robot.covariance(j, i);
      if (std::abs(a - b) > 1e-9 * std::max({1e-300, std::abs(a), std::abs(b)}))
        r.fail("covariance", "expected a symmetric matrix, got entries [" + std::to_string(i) +
                                 "][" + std::to_string(j) + "] and [" + std::to_string(j) + "][" +
                                 std::to_string(i) + "] that differ");
    }
  }
  // A covariance is positive semidefinite: a symmetric matrix with a
  // negative eigenvalue is no distribution, and the plant draws of a tuning
  // file's robust.from would come from another matrix (its nearest factor).
  // The tolerance is relative to the largest eigenvalue: the writer's 17
  // digits leave round-off far below it.
  if (robot.has_covariance) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen(robot.covariance,
                                                                           Eigen::EigenvaluesOnly);
    const double largest = eigen.eigenvalues().cwiseAbs().maxCoeff();
    if (eigen.info() != Eigen::Success || eigen.eigenvalues()(0) < -1e-9 * largest) {
      char smallest[32];
      std::snprintf(smallest, sizeof smallest, "%.3g", eigen.eigenvalues()(0));
      r.fail("covariance",
             std::string("expected a positive semidefinite matrix, got one with eigenvalue ") +
                 smallest);
    }
  }
  if (root["delay_s"]) {
    robot.delay_s = r.number(root["delay_s"], "delay_s");
    if (*robot.delay_s < 0.0)
      r.fail("delay_s", "expected a dead time >= 0 s, got " + describe_node(root["delay_s"]));
  }
  robot.unidentifiable = r.names(root["unidentifiable"], "unidentifiable");
  robot.fixed = r.names(root["fixed"], "fixed");
  for (const auto* list : {&robot.unidentifiable, &robot.fixed})
    for (const auto& n : *list)
      if (phi_index(n) < 0)
        r.fail(list == &robot.fixed ? "fixed" : "unidentifiable",
               "expected names phi1 .. phi6, got '" + io::one_line(n, 60) + "'");
  if (const YAML::Node src = root["source"]) {
    r.expect_map(src, "source", {"files", "method", "samples", "loss"});
    robot.files = r.names(src["files"], "source.files");
    for (const char* key : {"method", "loss"}) {
      const YAML::Node v = src[key];
      if (!v) continue;
      (std::string(key) == "method" ? robot.method : robot.loss) =
          r.string(v, std::string("source.") + key);
    }
    if (src["samples"]) {
      const double s = r.number(src["samples"], "source.samples");
      if (s < 0 || s != std::floor(s)) r.fail("source.samples", "expected a whole number >= 0");
      robot.samples = static_cast<std::size_t>(s);
    }
  }
  return robot;
}

}  // namespace formtune
