#include "formtune/io/yaml_reader.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace formtune {

YAML::Node parse_yaml(const std::string& text, const std::string& label) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << label << ": line " << e.mark.line + 1 << ", column " << e.mark.column + 1
       << ": not valid YAML (" << e.msg << ")";
    throw InputError(os.str());
  }
}

YAML::Node load_yaml_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_yaml(buffer.str(), path);
}

std::string describe_node(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsSequence()) return "a list of " + std::to_string(node.size());
  if (node.IsMap()) return "a mapping";
  return "'" + node.Scalar() + "'";
}

std::string key_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string index_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

void YamlReader::fail(const std::string& path, const std::string& what) const {
  const std::string full = qualify(path);
  throw InputError(label_ + ": " + (full.empty() ? std::string("(top level)") : full) + ": " + what);
}

void YamlReader::expect_map(const YAML::Node& node, const std::string& path,
                            std::initializer_list<std::string_view> allowed) const {
  std::vector<std::string> keys(allowed.begin(), allowed.end());
  expect_map(node, path, keys);
}

void YamlReader::expect_map(const YAML::Node& node, const std::string& path,
                            const std::vector<std::string>& allowed) const {
  if (!node.IsMap()) fail(path, "expected a mapping, got " + describe_node(node));
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    bool known = false;
    for (const auto& a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(key_path(path, key), "unknown key (expected one of: " + list + ")");
    }
  }
}

YAML::Node YamlReader::required(const YAML::Node& map, const std::string& path,
                                const char* key) const {
  const YAML::Node node = map[key];
  if (!node.IsDefined() || node.IsNull()) fail(key_path(path, key), "required key is missing");
  return node;
}

bool YamlReader::try_number(const YAML::Node& node, double& value) const {
  if (!node.IsScalar()) return false;
  const std::string& text = node.Scalar();
  // yaml-cpp would read "true" or "0x1" loosely; accept only decimal
  // numbers and YAML's .inf/.nan (refused below as non-finite).
  try {
    std::size_t used = 0;
    value = std::stod(text, &used);
    if (used != text.size()) return false;
  } catch (const std::exception&) {
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      return false;
    }
  }
  return true;
}

double YamlReader::number(const YAML::Node& node, const std::string& path) const {
  double v = 0.0;
  if (!try_number(node, v)) fail(path, "expected a number, got " + describe_node(node));
  if (!std::isfinite(v)) fail(path, "expected a finite number, got " + describe_node(node));
  return v;
}

double YamlReader::positive(const YAML::Node& node, const std::string& path) const {
  const double v = number(node, path);
  if (!(v > 0.0)) fail(path, "expected a number > 0, got " + describe_node(node));
  return v;
}

double YamlReader::non_negative(const YAML::Node& node, const std::string& path) const {
  const double v = number(node, path);
  if (!(v >= 0.0)) fail(path, "expected a number >= 0, got " + describe_node(node));
  return v;
}

long YamlReader::whole_number(const YAML::Node& node, const std::string& path,
                              long min_value) const {
  const double v = number(node, path);
  if (v != std::floor(v) || v < static_cast<double>(min_value) || v > 1e15)
    fail(path, "expected a whole number >= " + std::to_string(min_value) + ", got " +
                   describe_node(node));
  return static_cast<long>(v);
}

std::string YamlReader::string(const YAML::Node& node, const std::string& path) const {
  if (!node.IsScalar()) fail(path, "expected a text value, got " + describe_node(node));
  return node.Scalar();
}

bool YamlReader::boolean(const YAML::Node& node, const std::string& path) const {
  if (node.IsScalar()) {
    const std::string& t = node.Scalar();
    if (t == "true") return true;
    if (t == "false") return false;
  }
  fail(path, "expected true or false, got " + describe_node(node));
}

Eigen::VectorXd YamlReader::numbers(const YAML::Node& node, const std::string& path,
                                    int size) const {
  const std::string expected = "expected a list of " + std::to_string(size) + " numbers";
  if (!node.IsSequence() || static_cast<int>(node.size()) != size)
    fail(path, expected + ", got " + describe_node(node));
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v(i) = number(node[i], index_path(path, i));
  return v;
}

Eigen::VectorXd YamlReader::number_or_numbers(const YAML::Node& node, const std::string& path,
                                              int size) const {
  if (node.IsSequence()) {
    if (static_cast<int>(node.size()) != size)
      fail(path, "expected a number or a list of " + std::to_string(size) + " numbers, got " +
                     describe_node(node));
    return numbers(node, path, size);
  }
  double v = 0.0;
  if (!try_number(node, v))
    fail(path, "expected a number or a list of " + std::to_string(size) + " numbers, got " +
                   describe_node(node));
  return Eigen::VectorXd::Constant(size, number(node, path));
}

}  // namespace formtune
