// The strict YAML reader (formats/yaml_reader.hpp): it refuses what yaml-cpp
// would read loosely (duplicate keys, non-text keys, numbers in disguise, a
// second document), deep nesting, alias bombs and self-referring aliases, and
// a directory given as a file; every message is one bounded line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fixtures/test_files.hpp"
#include "fixtures/test_scenarios.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/formats/yaml_reader.hpp"
#include "formtune/models/presets.hpp"

namespace formtune {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::preset_with;

fs::path fresh_dir(const std::string& name) { return testing::fresh_dir("io", name); }

std::string yaml_error(const std::string& text) {
  try {
    const YAML::Node root = parse_yaml(text, "s.yaml");
    parse_scenario(root, YamlReader("s.yaml"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(StrictYaml, RefusesWhatYamlCppReadsLoosely) {
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {preset_with("  duration: 50", "  duration: 50\n  duration: 60"),
       "s.yaml: simulation.duration: duplicate key (line"},
      {preset_with("  duration: 50", "  ? [a, b]\n  : 1\n  duration: 50"),
       "expected a text key, got a list of 2"},
      {preset_with("  duration: 50", "  ~: 1\n  duration: 50"), "expected a text key, got null"},
      {preset_with("  duration: 50", "  duration: ~"),
       "simulation.duration: expected a number, got null"},
      {preset_with("  duration: 50", "  duration: 0x10"),
       "simulation.duration: expected a number, got '0x10'"},
      {preset_with("  duration: 50", "  duration: \" 5\""),
       "simulation.duration: expected a number, got ' 5'"},
      {preset_with("  duration: 50", "  duration: !!str 5"),
       "simulation.duration: expected a number, got '5'"},
      {preset_with("  duration: 50", "  duration: '5'"),
       "simulation.duration: expected a number, got '5'"},
      {preset_with("  duration: 50", "  duration: 1e999"),
       "simulation.duration: expected a finite number"},
      {std::string(find_scenario_preset("paper-exp1")->yaml) + "---\nrobot: {}\n",
       "a second YAML document"},
      {preset_with("  duration: 50", "  duration: " + std::string(100000, '7') + "x"),
       "simulation.duration: expected a number, got '777777"},
  };
  for (const Case& c : cases) {
    const std::string e = yaml_error(c.text);
    EXPECT_THAT(e, HasSubstr(c.expected)) << c.text.substr(0, 300);
    EXPECT_LT(e.size(), 500u) << "a message is one short line";
    EXPECT_EQ(e.find('\n'), std::string::npos);
  }
  // What must stay accepted.
  EXPECT_EQ(yaml_error(preset_with("  duration: 50", "  duration: 5.0e1")), "(accepted)");
  EXPECT_EQ(yaml_error(preset_with("  duration: 50", "  duration: !!float 50")), "(accepted)");
  EXPECT_EQ(yaml_error(preset_with("  duration: 50", "  duration: +50.")), "(accepted)");
}

TEST(StrictYaml, DeepNestingIsRefusedNotACrash) {
  const std::string deep = std::string(200, '[') + std::string(200, ']');
  EXPECT_THROW(parse_yaml("x: " + deep, "deep.yaml"), InputError);
}

/// `a0: &x0 [1, 2]` then `aI: &xI [*x(I-1), *x(I-1)]`: about 1 KB that
/// expands to 2^(levels+2) nodes.
std::string alias_bomb(int levels) {
  std::string text = "a0: &x0 [1, 2]\n";
  for (int i = 1; i <= levels; ++i) {
    // (Appended piecewise: GCC 12 warns falsely on "literal" + std::string&&, -Wrestrict.)
    std::string prev = "*x";
    prev += std::to_string(i - 1);
    text += 'a';
    text += std::to_string(i) + ": &x" + std::to_string(i) + " [" + prev + ", " + prev + "]\n";
  }
  return text;
}

TEST(StrictYaml, AnAliasBombIsRefusedBeforeItIsWalked) {
  const std::string bomb = alias_bomb(40);
  EXPECT_LT(bomb.size(), 1200u);
  const std::string limit =
      "bomb.yaml: expands to more than " + std::to_string(kMaxYamlNodes) + " nodes (YAML aliases";
  try {
    parse_yaml(bomb, "bomb.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr(limit));
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
  // The same from a file, as every reader loads one, and with the bomb
  // under a key a scenario knows.
  const fs::path dir = fresh_dir("bomb");
  std::ofstream(dir / "bomb.yaml") << bomb;
  EXPECT_THROW(load_yaml_file((dir / "bomb.yaml").string()), InputError);
  std::string scenario = preset_with("  duration: 50", "  duration: 50\n  x: *x40");
  scenario = alias_bomb(40) + scenario;
  EXPECT_THAT(yaml_error(scenario), HasSubstr("nodes (YAML aliases"));
  // Aliases within the limit are read as copies.
  const YAML::Node small = parse_yaml(alias_bomb(10), "small.yaml");
  EXPECT_EQ(small["a10"].size(), 2u);
  EXPECT_EQ(small["a10"][1][1][0][0][0][0][0][0][0][0][1].Scalar(), "2");
}

TEST(StrictYaml, ASelfReferringAliasIsRefusedNotACrash) {
  EXPECT_THROW(parse_yaml("a: &x [1, *x]\n", "self.yaml"), InputError);
}

TEST(StrictYaml, TokensThatStartNoValueAreRefusedNotAnEndlessLoop) {
  // yaml-cpp's LoadAll reports empty documents forever after a lone ','
  // (a fuzzer found ",\n" as an identified-robot file): parse_yaml never calls it.
  for (const std::string text : {",\n", ",", "a: 1\n,\n", "  ,\n,"}) {
    try {
      (void)parse_yaml(text, "comma.yaml");
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("comma.yaml: line ")) << text;
      continue;
    }
    // Accepted as something: then it is one document, not a loop.
    SUCCEED();
  }
  EXPECT_THAT(yaml_error(",\n"), HasSubstr("not valid YAML"));
}

TEST(StrictYaml, ADirectoryAsAFileIsAnInputError) {
  const fs::path dir = fresh_dir("yamldir");
  try {
    load_yaml_file(dir.string());
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("is a directory"));
  }
}

}  // namespace
}  // namespace formtune
