// Identification logs (docs/formats.md §4) as the numeric code sees them: one
// robot run, one sample per row of the file. The commands of a sample are held
// from its t to the next sample's (zero-order hold); u, w are the velocities
// measured at t. Reading and writing the CSV files is
// formtune/formats/identification_log.hpp.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace formtune {

/// One robot run. All vectors have the same length (the number of samples).
struct IdentificationLog {
  std::string source;         ///< file name, for messages and reports
  std::vector<double> t;      ///< sample times [s], strictly increasing
  std::vector<double> u_ref;  ///< commanded linear velocity [m/s], held on [t_k, t_k+1)
  std::vector<double> w_ref;  ///< commanded angular velocity [rad/s], held on [t_k, t_k+1)
  std::vector<double> u;      ///< measured linear velocity at t_k [m/s]
  std::vector<double> w;      ///< measured angular velocity at t_k [rad/s]

  std::size_t size() const { return t.size(); }
};

/// Fewest samples a log may have (a fit of six parameters needs more than this,
/// but the limit is about the file being a log at all).
inline constexpr std::size_t kMinLogSamples = 10;

/// Commanded velocities alone (a command file to replay: columns t, u_ref, w_ref).
struct CommandLog {
  std::string source;
  std::vector<double> t, u_ref, w_ref;
  std::size_t size() const { return t.size(); }
};

}  // namespace formtune
