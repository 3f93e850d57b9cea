#include "formtune/formats/yaml_reader.hpp"

#include <cmath>
#include <cstdlib>
#include <regex>
#include <set>
#include <sstream>

#include <yaml-cpp/eventhandler.h>

#include "formtune/formats/atomic_file.hpp"

namespace formtune {

namespace {

std::string where(const std::string& label, const YAML::Mark& mark) {
  if (mark.is_null()) return label;
  return label + ": line " + std::to_string(mark.line + 1) + ", column " +
         std::to_string(mark.column + 1);
}

/// Mapping keys must be distinct scalars (yaml-cpp keeps duplicates and
/// returns the first); checked once for the whole document, which is also
/// where its size is bounded: an alias is a shared node, walked once per use,
/// so the walk counts nodes and stops at kMaxYamlNodes (every later reader
/// walks at most what this walk did).
struct KeyCheck {
  const std::string& label;
  std::size_t nodes = 0;
};

void check_keys(const YAML::Node& node, KeyCheck& check, const std::string& path, int depth) {
  const std::string& label = check.label;
  if (++check.nodes > kMaxYamlNodes)
    throw InputError(label + ": expands to more than " + std::to_string(kMaxYamlNodes) +
                     " nodes (YAML aliases count once per use)");
  if (depth > kMaxYamlDepth)
    throw InputError(where(label, node.Mark()) + ": nested deeper than " +
                     std::to_string(kMaxYamlDepth) + " levels");
  if (node.IsSequence()) {
    std::size_t i = 0;
    for (const auto& item : node) check_keys(item, check, index_path(path, i++), depth + 1);
  } else if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& entry : node) {
      if (!entry.first.IsScalar())
        throw InputError(where(label, entry.first.Mark()) + " (" +
                         (path.empty() ? "(top level)" : path) + "): expected a text key, got " +
                         describe_node(entry.first));
      const std::string& key = entry.first.Scalar();
      if (!seen.insert(key).second)
        throw InputError(label + ": " + key_path(path, io::one_line(key, 60)) +
                         ": duplicate key (" + where("", entry.first.Mark()).substr(2) + ")");
      check_keys(entry.second, check, key_path(path, key), depth + 1);
    }
  }
}

/// Counts the documents of a stream and where each starts, without building
/// nodes. yaml-cpp's LoadAll loops forever on some invalid input (a lone ','
/// makes every further HandleNextDocument report another empty document
/// without consuming a token), so parse_yaml never calls it: it asks for at
/// most two documents here and then loads the one with YAML::Load.
class DocumentCounter : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

}  // namespace

YAML::Node parse_yaml(const std::string& text, const std::string& label) {
  YAML::Node root;
  auto refuse = [&](const YAML::Mark& mark, const std::string& what) {
    std::ostringstream os;
    os << label << ": line " << mark.line + 1 << ", column " << mark.column + 1 << ": " << what;
    throw InputError(os.str());
  };
  try {
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    DocumentCounter counter;
    for (int k = 0; k < 2 && parser.HandleNextDocument(counter); ++k) {
    }
    if (counter.starts.size() > 1) {
      // A second document that starts where the first did consumed nothing:
      // a token that begins no value (yaml-cpp's parser does not refuse it).
      if (counter.starts[1].pos == counter.starts[0].pos)
        refuse(counter.starts[0],
               "not valid YAML (a token that starts no value, such as a lone ',')");
      refuse(counter.starts[1],
             "a second YAML document (expected one document, without '---' separators)");
    }
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    refuse(e.mark, "not valid YAML (" + io::one_line(e.msg, 120) + ")");
  }
  KeyCheck check{label};
  check_keys(root, check, "", 0);
  return root;
}

YAML::Node load_yaml_file(const std::string& path) {
  return parse_yaml(io::read_input_file(path, io::kMaxYamlFileBytes, "YAML file"), path);
}

std::string describe_node(const YAML::Node& node) {
  if (!node.IsDefined()) return "nothing";
  if (node.IsNull()) return "null";  // ~, null or no value after the colon
  if (node.IsSequence()) return "a list of " + std::to_string(node.size());
  if (node.IsMap()) return "a mapping";
  // Bounded and free of control bytes: a message is one short line.
  return "'" + io::one_line(node.Scalar(), 60) + "'";
}

std::string key_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string index_path(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

void YamlReader::fail(const std::string& path, const std::string& what) const {
  const std::string full = qualify(path);
  throw InputError(label_ + ": " + (full.empty() ? std::string("(top level)") : full) + ": " +
                   what);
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
    // parse_yaml checked that every key is a distinct scalar.
    const std::string key = entry.first.IsScalar() ? entry.first.Scalar() : std::string("?");
    bool known = false;
    for (const auto& a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(key_path(path, io::one_line(key, 60)), "unknown key (expected one of: " + list + ")");
    }
  }
}

YAML::Node YamlReader::required(const YAML::Node& map, const std::string& path,
                                const char* key) const {
  // A key given as null (duration: ~) is there: the reader of its value
  // says what was expected ("expected a number, got null").
  const YAML::Node node = map[key];
  if (!node.IsDefined()) fail(key_path(path, key), "required key is missing");
  return node;
}

bool YamlReader::try_number(const YAML::Node& node, double& value) const {
  if (!node.IsScalar()) return false;
  // A number is a plain scalar (a quoted or !!str-tagged one is text), or
  // one tagged !!int or !!float.
  const std::string& tag = node.Tag();
  if (tag != "?" && tag != "tag:yaml.org,2002:float" && tag != "tag:yaml.org,2002:int")
    return false;
  const std::string& text = node.Scalar();
  // Decimal numbers only (yaml-cpp and strtod would read "0x10", " 5" or
  // "1e5x" loosely), and YAML's .inf/.nan (refused later as non-finite).
  static const std::regex decimal(R"([-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?)");
  static const std::regex special(R"([-+]?\.(inf|Inf|INF)|\.(nan|NaN|NAN))");
  if (text.size() > 64) return false;
  if (std::regex_match(text, special)) {
    value = text.find("nan") != std::string::npos || text.find("NaN") != std::string::npos ||
                    text.find("NAN") != std::string::npos
                ? std::nan("")
                : (text[0] == '-' ? -INFINITY : INFINITY);
    return true;
  }
  if (!std::regex_match(text, decimal)) return false;
  // strtod gives +-HUGE_VAL (refused as non-finite) on overflow and the
  // nearest double (0 or subnormal) on underflow.
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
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

long YamlReader::whole_number(const YAML::Node& node, const std::string& path, long min_value,
                              long max_value) const {
  const double v = number(node, path);
  if (v != std::floor(v) || v < static_cast<double>(min_value))
    fail(path, "expected a whole number >= " + std::to_string(min_value) + ", got " +
                   describe_node(node));
  if (v > static_cast<double>(max_value))
    fail(path, "expected a whole number <= " + std::to_string(max_value) + ", got " +
                   describe_node(node));
  return static_cast<long>(v);
}

std::uint64_t YamlReader::unsigned_integer(const YAML::Node& node, const std::string& path) const {
  const std::string expected = "expected a whole number in [0, 18446744073709551615], got ";
  double v = 0.0;
  if (!try_number(node, v)) fail(path, "expected a number, got " + describe_node(node));
  std::string digits = node.Scalar();
  if (!digits.empty() && digits[0] == '+') digits.erase(0, 1);
  if (!digits.empty() && digits.find_first_not_of("0123456789") == std::string::npos) {
    // The digits themselves, not the nearest double (2^53 + 1 is itself).
    std::uint64_t value = 0;
    for (const char c : digits) {
      const std::uint64_t d = static_cast<std::uint64_t>(c - '0');
      if (value > (UINT64_MAX - d) / 10) fail(path, expected + describe_node(node));
      value = value * 10 + d;
    }
    return value;
  }
  // 1e3, 5.0: exact only while a double holds every whole number.
  if (!std::isfinite(v) || v != std::floor(v) || v < 0.0 || v > 9007199254740992.0)
    fail(path, expected + describe_node(node) +
                   (std::isfinite(v) && v == std::floor(v) && v > 0.0
                        ? " (beyond 2^53 write the digits, not an exponent)"
                        : ""));
  return static_cast<std::uint64_t>(v);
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
