#include "formtune/tuning/identification/identified_robot.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "formtune/models/errors.hpp"

namespace formtune {
namespace {

std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Scalar: return "'" + n.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a list of " + std::to_string(n.size());
    case YAML::NodeType::Map: return "a map";
    default: return "nothing";
  }
}

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(path_ + ": " + key + ": " + what);
  }

  double number(const YAML::Node& n, const std::string& key) const {
    double v = 0.0;
    if (!n.IsScalar()) fail(key, "expected a number, got " + describe(n));
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "expected a number, got " + describe(n));
    }
    if (!std::isfinite(v)) fail(key, "expected a finite number, got " + describe(n));
    return v;
  }

  std::optional<double> number_or_null(const YAML::Node& n, const std::string& key) const {
    if (n.IsNull()) return std::nullopt;
    return number(n, key);
  }

  YAML::Node list(const YAML::Node& n, const std::string& key, std::size_t size) const {
    if (!n.IsSequence() || n.size() != size)
      fail(key, "expected a list of " + std::to_string(size) + " numbers, got " + describe(n));
    return n;
  }

  std::vector<std::string> names(const YAML::Node& n, const std::string& key) const {
    std::vector<std::string> out;
    if (!n) return out;
    if (!n.IsSequence()) fail(key, "expected a list of names, got " + describe(n));
    for (std::size_t i = 0; i < n.size(); ++i) {
      if (!n[i].IsScalar()) fail(key + "[" + std::to_string(i) + "]", "expected a name, got " + describe(n[i]));
      out.push_back(n[i].Scalar());
    }
    return out;
  }

  void only_keys(const YAML::Node& map, const std::string& where, const std::set<std::string>& keys) const {
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      if (!keys.count(k)) {
        std::string allowed;
        for (const auto& a : keys) allowed += (allowed.empty() ? "" : ", ") + a;
        fail(where.empty() ? k : where + "." + k, "unknown key (expected one of " + allowed + ")");
      }
    }
  }

 private:
  std::string path_;
};

int phi_index(const std::string& name) {
  for (int i = 0; i < 6; ++i)
    if (name == kPhiNames[i]) return i;
  return -1;
}

}  // namespace

IdentifiedRobot read_identified_robot(const std::string& path) {
  Reader r(path);
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": cannot open the file");
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                     std::to_string(e.mark.column + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) r.fail("(top level)", "expected a map with phi, std_error, covariance, got " + describe(root));
  r.only_keys(root, "", {"phi", "std_error", "covariance", "unidentifiable", "fixed", "delay_s", "source"});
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
    if (*robot.delay_s < 0.0) r.fail("delay_s", "expected a dead time >= 0 s, got " + describe(root["delay_s"]));
  }
  robot.unidentifiable = r.names(root["unidentifiable"], "unidentifiable");
  robot.fixed = r.names(root["fixed"], "fixed");
  for (const auto* list : {&robot.unidentifiable, &robot.fixed})
    for (const auto& n : *list)
      if (phi_index(n) < 0) r.fail(list == &robot.fixed ? "fixed" : "unidentifiable",
                                   "expected names phi1 .. phi6, got '" + n + "'");
  if (const YAML::Node src = root["source"]) {
    if (!src.IsMap()) r.fail("source", "expected a map, got " + describe(src));
    r.only_keys(src, "source", {"files", "method", "samples", "loss"});
    robot.files = r.names(src["files"], "source.files");
    for (const char* key : {"method", "loss"}) {
      const YAML::Node v = src[key];
      if (!v) continue;
      if (!v.IsScalar()) r.fail(std::string("source.") + key, "expected a name, got " + describe(v));
      (std::string(key) == "method" ? robot.method : robot.loss) = v.Scalar();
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
  std::ofstream f(path);
  if (!f) throw InputError(path + ": cannot write the file");
  f << identified_robot_yaml(robot);
  if (!f) throw InputError(path + ": cannot write the file");
}

}  // namespace formtune
