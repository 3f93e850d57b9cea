// Strict, typed reading of YAML documents with messages that name the file,
// the key path and what was expected (docs/formats.md §1), e.g.
//   scenario.yaml: controller.gains.kV: expected a number or a list of 2 numbers, got a list of 3
// Shared by every file format of the program (scenarios, tuning files).
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include "formtune/models/errors.hpp"

namespace formtune {

/// Nesting deeper than this is refused (yaml-cpp recurses on it): the
/// top-level node is at depth 0, so a scalar may sit at depth kMaxYamlDepth.
inline constexpr int kMaxYamlDepth = 64;
/// A document of more nodes than this is refused, counting a node once per
/// use: an alias (*name) counts as a copy of what its anchor names, so a
/// small file of aliases of aliases cannot make a reader walk 2^40 nodes.
inline constexpr std::size_t kMaxYamlNodes = 1000000;

/// Parses YAML text; a syntax error becomes an InputError with line and
/// column; nesting deeper than kMaxYamlDepth, more than kMaxYamlNodes nodes,
/// a duplicate or non-text key, or a second document is an InputError too.
YAML::Node parse_yaml(const std::string& text, const std::string& label);
/// Reads and parses a file; a missing or unreadable file is an InputError.
YAML::Node load_yaml_file(const std::string& path);

/// "a list of 3", "a mapping", "'abc'", "null", "nothing" (absent): how a node reads in a message.
std::string describe_node(const YAML::Node& node);

/// Joins key paths: key_path("controller", "gains") == "controller.gains",
/// index_path("initial", 1) == "initial[1]".
std::string key_path(const std::string& parent, const std::string& key);
std::string index_path(const std::string& parent, std::size_t index);

class YamlReader {
 public:
  explicit YamlReader(std::string file_label, std::string path_prefix = "")
      : label_(std::move(file_label)), prefix_(std::move(path_prefix)) {}

  const std::string& label() const { return label_; }

  /// The same file, reading a document nested at key path `prefix` (e.g. a
  /// scenario written inline in a tuning file): messages name the full path.
  YamlReader within(const std::string& prefix) const { return YamlReader(label_, qualify(prefix)); }
  /// "key.path: …" (a path relative to the document) as a path of the file.
  std::string qualify(const std::string& text) const {
    return prefix_.empty() ? text : text.empty() ? prefix_ : prefix_ + "." + text;
  }

  /// Throws InputError("<file>: <path>: <what>").
  [[noreturn]] void fail(const std::string& path, const std::string& what) const;

  /// The node must be a mapping whose keys are all in `allowed`.
  void expect_map(const YAML::Node& node, const std::string& path,
                  std::initializer_list<std::string_view> allowed) const;
  void expect_map(const YAML::Node& node, const std::string& path,
                  const std::vector<std::string>& allowed) const;
  /// map[key], which must be present (it may be null: the caller's typed
  /// reader then refuses it, saying "got null").
  YAML::Node required(const YAML::Node& map, const std::string& path, const char* key) const;

  double number(const YAML::Node& node, const std::string& path) const;
  double positive(const YAML::Node& node, const std::string& path) const;
  double non_negative(const YAML::Node& node, const std::string& path) const;
  /// A whole number in [min_value, max_value] (the message says which bound
  /// and the value given).
  long whole_number(const YAML::Node& node, const std::string& path, long min_value,
                    long max_value = 1000000000000000L) const;
  /// A whole number in [0, 2^64 - 1], read exactly from its digits (a seed):
  /// 18446744073709551615 is itself, not the nearest double.
  std::uint64_t unsigned_integer(const YAML::Node& node, const std::string& path) const;
  std::string string(const YAML::Node& node, const std::string& path) const;
  bool boolean(const YAML::Node& node, const std::string& path) const;

  /// A list of exactly `size` numbers.
  Eigen::VectorXd numbers(const YAML::Node& node, const std::string& path, int size) const;
  /// A number (repeated `size` times) or a list of exactly `size` numbers.
  Eigen::VectorXd number_or_numbers(const YAML::Node& node, const std::string& path,
                                    int size) const;

 private:
  bool try_number(const YAML::Node& node, double& value) const;
  std::string label_;
  std::string prefix_;
};

}  // namespace formtune
