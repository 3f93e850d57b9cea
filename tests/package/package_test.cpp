// The installed package (cmake --install into a temporary prefix) as another
// project sees it: examples/robot_loop, built against the prefix alone,
// prints the metrics `formtune simulate --json` prints, to a relative 1e-9
// (they are the same code in the same order, so in fact equal); a consumer
// of formtune::controllers alone has no Ceres, SUNDIALS, NLopt, yaml-cpp or
// MPI on its compile or link lines and computes what the library computes
// here; the program and the package report one version.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "cli_helpers.hpp"
#include "formtune/controllers/sampled_controller.hpp"
#include "formtune/version.hpp"

namespace formtune {
namespace {

namespace fs = std::filesystem;
using testing::read_text;

fs::path work_dir() {
  static const fs::path dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("formtune-package-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

/// Runs a shell command through the tests' one runner (cli_helpers.hpp), its
/// output and errors into `log`; returns the exit status.
int run(const std::string& command, const fs::path& log) {
  const testing::ProgramRun r =
      testing::run_command("{ " + command + "\n} 2>&1", log.parent_path() / "run");
  std::ofstream(log, std::ios::binary) << r.out << r.err;
  return r.exit_status;
}

std::string quoted(const fs::path& p) {
  // (Appended piecewise: GCC 12 warns falsely on "'" + s + "'", -Wrestrict.)
  std::string s(1, '\'');
  s += p.string();
  s += '\'';
  return s;
}

/// The prefix, installed once for the whole suite.
const fs::path& prefix() {
  static const fs::path p = [] {
    const fs::path dir = work_dir() / "prefix";
    const fs::path log = work_dir() / "install.log";
    const int status = run(std::string("'") + FORMTUNE_CMAKE_COMMAND + "' --install " +
                               quoted(FORMTUNE_BUILD_DIR) + " --prefix " + quoted(dir),
                           log);
    EXPECT_EQ(status, 0) << read_text(log);
    return dir;
  }();
  return p;
}

/// Configures and builds a consumer project against the prefix alone.
fs::path build_consumer(const fs::path& source, const std::string& name) {
  const fs::path build = work_dir() / (name + "-build");
  const fs::path log = work_dir() / (name + ".log");
  std::string configure = std::string("'") + FORMTUNE_CMAKE_COMMAND + "' -S " + quoted(source) +
                          " -B " + quoted(build) + " -DCMAKE_BUILD_TYPE=Release" +
                          " -DCMAKE_PREFIX_PATH=" + quoted(prefix()) +
                          " -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF" + " -DCMAKE_CXX_COMPILER='" +
                          FORMTUNE_CXX_COMPILER + "'";
  if (std::string(FORMTUNE_CXX_LAUNCHER).size() > 0)
    configure += std::string(" -DCMAKE_CXX_COMPILER_LAUNCHER='") + FORMTUNE_CXX_LAUNCHER + "'";
  EXPECT_EQ(run(configure, log), 0) << read_text(log);
  EXPECT_EQ(run(std::string("'") + FORMTUNE_CMAKE_COMMAND + "' --build " + quoted(build), log), 0)
      << read_text(log);
  return build;
}

nlohmann::json run_json(const std::string& command, const std::string& name) {
  const fs::path out = work_dir() / (name + ".json");
  const int status = run(command + " >" + quoted(out) + " 2>&1; exit $?", work_dir() / "ignored");
  const std::string text = read_text(out);
  EXPECT_EQ(status, 0) << command << "\n" << text;
  try {
    return nlohmann::json::parse(text);
  } catch (const std::exception&) {
    ADD_FAILURE() << command << ": not JSON:\n" << text;
    return {};
  }
}

void expect_relative(double got, double expected, const std::string& what) {
  EXPECT_LE(std::abs(got - expected), 1e-9 * std::abs(expected))
      << what << ": " << got << " vs " << expected;
}

/// Sampled-mode scenarios: both presets at Ts = 0.1 (exp2 with its
/// disturbance between two samples), exp1 with a command delay of 1.5
/// samples, saturation and anti-windup, and a lemniscate with another robot,
/// saturation, a per-parameter disturbance and the sign switch.
std::vector<fs::path> sampled_scenarios() {
  const std::string source = FORMTUNE_SOURCE_DIR;
  std::vector<fs::path> files;
  auto edited = [&](const std::string& preset, const std::string& name, const std::string& from,
                    const std::string& to, const std::string& from2 = {},
                    const std::string& to2 = {}) {
    std::string text = read_text(source + "/models/presets/" + preset + ".yaml");
    text.replace(text.find(from), from.size(), to);
    if (!from2.empty()) text.replace(text.find(from2), from2.size(), to2);
    files.push_back(testing::write_temp_file(name, text));
  };
  edited("paper-exp1", "exp1-sampled.yaml", "  duration: 50\n",
         "  duration: 50\n  sample_time: 0.1\n");
  edited("paper-exp1", "exp1-delayed.yaml", "  duration: 50\n",
         "  duration: 50\n  sample_time: 0.1\n", "  a: 0.2\n",
         "  a: 0.2\n  delay: 0.15\n  saturation: {u_max: 0.75, w_max: 1.745}\n");
  files.back() = testing::write_temp_file("exp1-delayed.yaml",
                                          read_text(files.back()) + "  anti_windup: conditional\n");
  edited("paper-exp2", "exp2-sampled.yaml", "  duration: 100\n",
         "  duration: 100\n  sample_time: 0.1\n", "  time: 50\n", "  time: 50.05\n");
  files.push_back(testing::write_temp_file("lemniscate-sampled.yaml", R"(robot:
  a: 0.25
  phi: [0.3037, 0.2768, -0.0004018, 0.9835, 0.003818, 1.0725]
  phi_model: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]
  saturation: {u_max: 0.5, w_max: 1.2}
reference: {type: lemniscate, center: [0, 0], radius: 6, rate: 0.03, d1: 1.5, d2: 1.8, beta: 1.2}
initial:
  - {x: 0.3, y: 0.9, psi: 0.7}
  - {x: -0.8, y: -0.4, psi: 0.9, u: 0.05}
  - {x: 0.9, y: -0.6, psi: 0.6, w: 0.1}
simulation: {duration: 60, sample_time: 0.05, rtol: 1e-7, atol: 1e-9}
disturbance: {time: 20.025, factor: [1.2, 0.9, 1, 1.1, 1, 0.95]}
controller:
  name: smc-smcv
  gains: {switch: sign, kV: [0.5, 0.7], lambda_iF: [1, 1, 1, 0.5, 0.5, 1]}
)"));
  return files;
}

/// The prefix and the consumers' build trees are removed when the test ends.
class RemoveWorkDir : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(work_dir(), ignored);
  }
};
const auto* const remove_work_dir = ::testing::AddGlobalTestEnvironment(new RemoveWorkDir);

TEST(InstalledPackageTest, RobotLoopBuiltAgainstThePrefixMatchesSimulate) {
  const fs::path build =
      build_consumer(fs::path(FORMTUNE_SOURCE_DIR) / "examples/robot_loop", "robot_loop");
  const fs::path robot_loop = build / "robot_loop";
  ASSERT_TRUE(fs::exists(robot_loop));
  int compared = 0;
  for (const fs::path& scenario : sampled_scenarios()) {
    for (const char* cascade : {"pd", "pd-di", "pd-smcv", "smc", "smc-smcv", "smc-di"}) {
      // A copy with the cascade named in the file: robot_loop takes a scenario only.
      std::string text = read_text(scenario);
      const std::regex name_line("  name: [a-z-]+");
      text = std::regex_replace(text, name_line, std::string("  name: ") + cascade,
                                std::regex_constants::format_first_only);
      const fs::path file =
          testing::write_temp_file(scenario.stem().string() + "-" + cascade + ".yaml", text);
      const nlohmann::json loop = run_json(quoted(robot_loop) + " " + quoted(file), "loop");
      const nlohmann::json sim =
          run_json(quoted(FORMTUNE_PROGRAM) + " simulate " + quoted(file) + " --json", "simulate");
      ASSERT_TRUE(loop.contains("ise") && sim.contains("ise")) << file;
      ASSERT_EQ(loop.size(), 2u);  // {"ise": …, "effort": …}, nothing else
      for (const char* q : {"d1", "d2", "beta", "xc", "yc", "theta"})
        expect_relative(loop["ise"][q].get<double>(), sim["ise"][q].get<double>(),
                        file.string() + " ise." + q);
      expect_relative(loop["effort"].get<double>(), sim["effort"].get<double>(),
                      file.string() + " effort");
      ++compared;
    }
  }
  EXPECT_EQ(compared, 24);
  // A continuous scenario is refused with exit 2 and the reason.
  const fs::path log = work_dir() / "continuous.log";
  EXPECT_EQ(run(quoted(robot_loop) + " paper-exp1", log), 2);
  EXPECT_NE(read_text(log).find("simulation.sample_time"), std::string::npos) << read_text(log);
}

TEST(InstalledPackageTest, AControllersOnlyConsumerNeedsEigenAlone) {
  const fs::path build = build_consumer(
      fs::path(FORMTUNE_SOURCE_DIR) / "tests/package/controllers_only", "controllers_only");
  const fs::path dir = build / "CMakeFiles/controllers_only.dir";
  const std::string link = read_text(dir / "link.txt"), flags = read_text(dir / "flags.make");
  ASSERT_FALSE(link.empty());
  ASSERT_NE(link.find("libformtune_controllers.a"), std::string::npos) << link;
  for (const std::string& lines : {link, flags}) {
    std::string lower = lines;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    for (const char* heavy : {"ceres", "sundials", "nlopt", "yaml-cpp", "yaml", "openmpi", "libmpi",
                              "mpi_cxx", "-lmpi", "glog", "formtune_simulation"})
      EXPECT_EQ(lower.find(heavy), std::string::npos) << heavy << " in\n" << lines;
  }
  // It runs, and computes what the library computes in this test.
  const fs::path out = work_dir() / "controllers_only.out";
  ASSERT_EQ(run(quoted(build / "controllers_only") + " >" + quoted(out) + "; exit $?",
                work_dir() / "ignored"),
            0);
  SampledController controller(CascadeConfig{}, 0.1);
  std::array<RobotState, 3> robots;
  robots[0] << 10.5, 1.5, 1.5707963267948966, 0.0, 0.0;
  robots[1] << 9.5, 0.0, 1.5707963267948966, 0.0, 0.0;
  robots[2] << 11.5, -0.5, 1.5707963267948966, 0.0, 0.0;
  const ControlOutput& c = controller.step(0.0, robots, evaluate_reference(ReferenceSpec{}, 0.0));
  std::string expected = std::string("formtune ") + FORMTUNE_VERSION + " U_ref";
  char number[64];
  for (int k = 0; k < 6; ++k) {
    std::snprintf(number, sizeof number, " %.17g", c.U_ref(k));
    expected += number;
  }
  EXPECT_EQ(read_text(out), expected + "\n");
}

TEST(InstalledPackageTest, TheProgramAndThePackageReportOneVersion) {
  const testing::ProgramRun r = testing::run_formtune("--version");
  EXPECT_EQ(r.exit_status, 0);
  EXPECT_EQ(r.out, std::string("formtune ") + FORMTUNE_VERSION + "\n");
  const std::string version_file =
      read_text(prefix() / "lib/cmake/formtune/formtuneConfigVersion.cmake");
  EXPECT_NE(version_file.find(std::string("set(PACKAGE_VERSION \"") + FORMTUNE_VERSION + "\")"),
            std::string::npos);
  // The installed program is the same version.
  const fs::path log = work_dir() / "installed-version.log";
  EXPECT_EQ(run(quoted(prefix() / "bin/formtune") + " --version", log), 0);
  EXPECT_EQ(read_text(log), r.out);
  EXPECT_TRUE(fs::exists(prefix() / "include/formtune/controllers/sampled_controller.hpp"));
  EXPECT_TRUE(fs::exists(prefix() / "share/doc/formtune/LICENSE"));
}

}  // namespace
}  // namespace formtune
