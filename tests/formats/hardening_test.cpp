// Files and readers under faults (formats/atomic_file.hpp, formats/yaml_reader.hpp):
// a failed write leaves the old file whole and names the file; a lock is
// exclusive; input is bounded; the YAML reader refuses what yaml-cpp would
// read loosely; parallel_for returns a worker's exception to the caller.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/yaml_reader.hpp"
#include "formtune/models/presets.hpp"
#include "formtune/simulation/detail/parallel_for.hpp"
#include "formtune/formats/scenario_yaml.hpp"

namespace formtune {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("formtune_io_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Names in `dir` other than `keep`: temporaries or locks left behind.
std::vector<std::string> strays(const fs::path& dir, const std::vector<std::string>& keep) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (std::find(keep.begin(), keep.end(), name) == keep.end()) out.push_back(name);
  }
  return out;
}

struct FaultGuard {
  ~FaultGuard() { io::testing::fail_writes_after(-1); }
};

TEST(AtomicFile, ReplacesTheTargetOnlyWhenComplete) {
  const fs::path dir = fresh_dir("atomic");
  const fs::path target = dir / "out.csv";
  std::ofstream(target) << "old contents\n";
  {
    io::AtomicFile f(target, "table");
    f.stream() << "new contents\n";
    f.flush();
    EXPECT_EQ(read(target), "old contents\n");  // not yet
    f.commit();
  }
  EXPECT_EQ(read(target), "new contents\n");
  {
    io::AtomicFile f(target, "table");
    f.stream() << "abandoned\n";
  }  // destroyed uncommitted: as if never written
  EXPECT_EQ(read(target), "new contents\n");
  EXPECT_THAT(strays(dir, {"out.csv"}), ::testing::IsEmpty());
}

TEST(AtomicFile, AFailedWriteIsARunFailureNamingTheFileAndKeepsTheOldOne) {
  FaultGuard guard;
  const fs::path dir = fresh_dir("fault");
  const fs::path target = dir / "trace.csv";
  std::ofstream(target) << "old\n";
  // Fail after 100 kB: the failure comes from a buffer flush in the middle
  // and again from the final flush when the budget is smaller than a buffer.
  for (long long budget : {100000LL, 10LL, 0LL}) {
    io::testing::fail_writes_after(budget);
    try {
      io::write_file_atomically(target, "trace file", [](std::ostream& out) {
        for (int i = 0; i < 20000; ++i) out << "row " << i << ", some numbers 1.2345678\n";
      });
      ADD_FAILURE() << "a failed write passed for success (budget " << budget << ")";
    } catch (const RunFailure& e) {
      EXPECT_THAT(e.what(), HasSubstr(target.string() + ": cannot write the trace file"));
      EXPECT_THAT(e.what(), HasSubstr("No space left on device"));
    }
    EXPECT_EQ(read(target), "old\n");
    EXPECT_THAT(strays(dir, {"trace.csv"}), ::testing::IsEmpty());
  }
}

TEST(AtomicFile, PublishedFilesKeepTheirRowsWhenALaterWriteFails) {
  FaultGuard guard;
  const fs::path dir = fresh_dir("publish");
  const fs::path target = dir / "h.csv";
  io::AtomicFile f(target, "history");
  f.stream() << "header\nrow 1\n";
  f.publish();
  EXPECT_EQ(read(target), "header\nrow 1\n");
  io::testing::fail_writes_after(3);
  f.stream() << "row 2\n";
  EXPECT_THROW(f.flush(), RunFailure);
  // A torn last line at worst: what was published is still there.
  EXPECT_EQ(read(target).rfind("header\nrow 1\n", 0), 0u);
}

TEST(AtomicFile, AMissingDirectoryIsBadInput) {
  EXPECT_THROW(io::AtomicFile("/nonexistent-dir/x.csv", "table"), InputError);
  const fs::path dir = fresh_dir("isdir");
  EXPECT_THROW(io::AtomicFile(dir, "table"), InputError);
}

TEST(FileLock, IsExclusiveAndReleased) {
  const fs::path dir = fresh_dir("lock");
  const fs::path target = dir / "h.csv";
  {
    io::FileLock first(target);
    EXPECT_TRUE(fs::exists(target.string() + ".lock"));
    try {
      io::FileLock second(target);  // another open file description: flock refuses it
      ADD_FAILURE() << "two locks on one history";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("in use by another formtune process"));
    }
  }
  EXPECT_FALSE(fs::exists(target.string() + ".lock"));
  // A lock file left by a killed process (not held) is taken over.
  std::ofstream(target.string() + ".lock") << "";
  EXPECT_NO_THROW(io::FileLock again(target));
}

TEST(SameFile, OutputsThatAreInputsAreRefused) {
  const fs::path dir = fresh_dir("same");
  std::ofstream(dir / "t.yaml") << "x: 1\n";
  EXPECT_THROW(io::refuse_same_file(dir / "t.yaml", "history", dir / "t.yaml", "tuning file"),
               InputError);
  EXPECT_THROW(io::refuse_same_file(dir / "." / "t.yaml", "history", dir / "t.yaml", "tuning file"),
               InputError);
  fs::create_symlink(dir / "t.yaml", dir / "link.yaml");
  EXPECT_THROW(io::refuse_same_file(dir / "link.yaml", "history", dir / "t.yaml", "tuning file"),
               InputError);
  EXPECT_NO_THROW(io::refuse_same_file(dir / "h.csv", "history", dir / "t.yaml", "tuning file"));
}

TEST(InputFiles, AreBoundedAndMustBeRegularFiles) {
  const fs::path dir = fresh_dir("input");
  try {
    io::read_input_file(dir, 100, "robot file");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("is a directory, expected a robot file"));
  }
  std::ofstream(dir / "big.yaml") << std::string(2000, 'x');
  try {
    io::read_input_file(dir / "big.yaml", 1000, "YAML file");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("larger than the limit"));
  }
  EXPECT_EQ(io::read_input_file(dir / "big.yaml", 2000, "YAML file").size(), 2000u);
}

// A name the file system refuses outright (a component longer than NAME_MAX,
// ENAMETOOLONG) made std::filesystem::exists throw filesystem_error out of
// the tuning and sweep readers (found by fuzz_sweep_yaml): such a path is
// absent, and the reader says so in one line.
TEST(InputFiles, APathTheSystemRefusesIsAbsentNotAnException) {
  const std::string too_long(300, 'B');
  EXPECT_FALSE(io::path_exists(too_long));
  EXPECT_FALSE(io::is_regular_file_at(fs::path(too_long) / "x.yaml"));
  EXPECT_TRUE(io::path_exists(fs::temp_directory_path()));
  try {
    load_scenario(too_long);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no such file, and not a preset"));
  }
  try {
    resolve_scenario_reference(YamlReader("t.yaml"), too_long, fresh_dir("long_name"),
                               "scenarios[0]");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("t.yaml: scenarios[0]: expected a scenario file"));
  }
  EXPECT_EQ(resolve_scenario_reference(YamlReader("t.yaml"), "paper-exp1", {}, "scenario"),
            "paper-exp1");
}

TEST(Messages, AreOneBoundedLineWithoutControlBytes) {
  const std::string huge(5'000'000, 'a');
  EXPECT_LE(io::one_line(huge).size(), 410u);
  EXPECT_EQ(io::one_line("a\nb\x1b[31m"), "a\\x0Ab\\x1B[31m");
  EXPECT_EQ(io::one_line("\xEF\xBB\xBFt,u"), "\\xEF\\xBB\\xBFt,u");
  // Cut at a character, not inside one: "é" is two bytes.
  EXPECT_EQ(io::one_line("éééé", 2), "éé…");
}

std::string yaml_error(const std::string& text) {
  try {
    const YAML::Node root = parse_yaml(text, "s.yaml");
    parse_scenario(root, YamlReader("s.yaml"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

std::string preset_with(const std::string& from, const std::string& to) {
  std::string text(find_scenario_preset("paper-exp1")->yaml);
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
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

TEST(StrictYaml, ErrorMessagesAreOneBoundedLineWhateverTheyQuote) {
  // Messages quote input (names, scalars, paths); the error itself keeps
  // them on one line, bounded, so a library caller never gets raw control bytes.
  std::string quoted = "x.yaml: scenario: got 'pa\npe";
  quoted.push_back('\0');
  quoted += "r" + std::string(10000, 'y') + "'";
  const InputError e(quoted);
  const std::string what = e.what();
  EXPECT_EQ(what.find('\n'), std::string::npos);
  EXPECT_EQ(what.find('\0'), std::string::npos);
  EXPECT_THAT(what, HasSubstr("pa\\x0Ape\\x00r"));
  EXPECT_LT(what.size(), kMaxErrorMessageChars + 10);
  EXPECT_EQ(one_line(what), one_line(one_line(what)));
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

TEST(ParallelFor, RethrowsTheFirstExceptionOnTheCallersThread) {
  for (int threads : {1, 2, 4}) {
    std::vector<int> done(100, 0);
    try {
      parallel_for(100, threads, [&](int i) {
        if (i == 37) throw InputError("job 37 failed");
        done[static_cast<std::size_t>(i)] = 1;
      });
      ADD_FAILURE() << "the exception was lost";
    } catch (const InputError& e) {  // the type it was thrown with
      EXPECT_STREQ(e.what(), "job 37 failed");
    }
  }
  std::vector<int> all(1000, 0);
  parallel_for(1000, 3, [&](int i) { all[static_cast<std::size_t>(i)] += 1; });
  EXPECT_EQ(std::count(all.begin(), all.end(), 1), 1000);
}

}  // namespace
}  // namespace formtune
