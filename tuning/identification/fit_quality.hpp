// Fit quality by simulation (internal to formtune::identification): each log's
// measured velocities beside the model's simulation of them (identification.hpp
// FitQuality, LogFit).
#pragma once

#include <array>
#include <vector>

#include "formtune/tuning/identification/identifier.hpp"

namespace formtune::identification::detail {

// Residual statistics of one channel; `noise` sets the 4-sigma outlier count.
ChannelFit channel_fit(const std::vector<double>& r, const std::vector<double>& y, double noise);

// Simulates every log from its initial state x0[e] with `phi` and summarizes
// the residuals (simulated - measured) per log and over all of them.
FitQuality fit_quality(const Identifier& id, const Phi& phi, const std::vector<PreparedLog>& logs,
                       const std::vector<std::array<double, 2>>& x0);

}  // namespace formtune::identification::detail
