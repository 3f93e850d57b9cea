// Files under faults (formats/atomic_file.hpp): a failed write leaves the
// old file whole and names the file; a lock is exclusive; an output that is
// an input is refused; input files are bounded and must be regular files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_helpers.hpp"
#include "fixtures/test_files.hpp"
#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/formats/yaml_reader.hpp"

namespace formtune {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
constexpr auto read = &testing::read_text;

fs::path fresh_dir(const std::string& name) { return testing::fresh_dir("io", name); }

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

}  // namespace
}  // namespace formtune
