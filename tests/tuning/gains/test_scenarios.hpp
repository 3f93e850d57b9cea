// Small scenarios for the tuning tests (short, so the suite stays fast).
#pragma once

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "cli_helpers.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/scenario.hpp"

namespace formtune::testing {

/// A scenario where the PD loop is exactly q~' = -k1 q~: the robots follow
/// their commands with a 10 µs lag (phi1 = phi2 = 1e-5, phi4 = phi6 = 1, no
/// phi3/phi5 coupling), and start in the desired triangle shifted by +0.5 m
/// in x, so only xc has an error: ISE_xc(k1) = 0.25 (1 - exp(-2 k1 T)) / (2 k1)
/// (up to a relative k1 × 1e-5 from the lag).
inline std::string analytic_scenario_yaml(double duration_s = 10.0, double lag_s = 1e-5,
                                          double sample_time_s = 0.0) {
  const double s3 = std::sqrt(12.0) / 3.0;  // centroid to r1 for d1 = d2 = 2, beta = pi/3
  const double y1 = 1.0 + s3, y23 = y1 - std::sqrt(3.0);
  std::ostringstream os;
  os.precision(17);
  os << "robot: {a: 0.2, phi: [" << lag_s << ", " << lag_s << ", 0, 1, 0, 1]}\n"
     << "reference: {type: circle, center: [1, 1], radius: 10, rate: 0.01, d1: 2, d2: 2,\n"
     << "            beta: " << std::numbers::pi / 3 << ", theta: 0}\n"
     << "initial:\n"
     << "  - {x: 11.5, y: " << y1 << ", psi: 1.5707963267948966}\n"
     << "  - {x: 10.5, y: " << y23 << ", psi: 1.5707963267948966}\n"
     << "  - {x: 12.5, y: " << y23 << ", psi: 1.5707963267948966}\n"
     << "simulation: {duration: " << duration_s;
  if (sample_time_s > 0.0) os << ", sample_time: " << sample_time_s;
  os << "}\n"
     << "controller: {name: pd, gains: {k1: 1}}\n";
  return os.str();
}

inline double analytic_ise_xc(double k1, double duration_s) {
  return 0.25 * (1.0 - std::exp(-2.0 * k1 * duration_s)) / (2.0 * k1);
}

/// paper-exp1 shortened to `duration_s`, optionally sampled.
inline std::string short_paper_yaml(double duration_s, const std::string& controller,
                                    double sample_time_s = 0.0) {
  std::ostringstream os;
  os << "robot: {a: 0.2, phi: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]}\n"
     << "reference: {type: circle, center: [1, 1], radius: 10, rate: 0.01, d1: 2.0, d2: 2.0,\n"
     << "            beta: 1.0471975511965976, theta: tangent}\n"
     << "initial:\n"
     << "  - {x: 10.5, y: 1.5, psi: 1.5707963267948966}\n"
     << "  - {x: 9.5, y: 0.0, psi: 1.5707963267948966}\n"
     << "  - {x: 11.5, y: -0.5, psi: 1.5707963267948966}\n"
     << "simulation: {duration: " << duration_s;
  if (sample_time_s > 0.0) os << ", sample_time: " << sample_time_s;
  os << "}\ncontroller: {name: " << controller << "}\n";
  return os.str();
}

/// A fresh directory under the system temp dir for one test.
inline std::filesystem::path test_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("formtune_tuning_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

/// A file's text.
inline std::string read_text_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// `formtune ARGS` (ARGS already shell-quoted), its output kept in DIR
/// (the runner of cli_helpers.hpp).
inline ProgramRun run_program(const std::filesystem::path& dir, const std::string& args) {
  return run_formtune(args, dir);
}

}  // namespace formtune::testing
