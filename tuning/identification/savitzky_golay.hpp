// Savitzky–Golay smoothing and differentiation for irregularly sampled signals:
// at each sample t_k a polynomial of degree `degree` in (t - t_k) is fitted by
// least squares to the samples within |t - t_k| <= half_window_s (widened to the
// nearest `degree + 2` samples where the data are sparse, e.g. across a gap), and
// its value and slope at t_k are the smoothed signal and its derivative.
// On uniform samples this is the classical Savitzky–Golay filter.
#pragma once

#include <vector>

namespace formtune::identification {

struct SavitzkyGolaySettings {
  int degree = 2;              ///< polynomial degree (>= 1)
  double half_window_s = 0.1;  ///< half width of the time window [s] (> 0)
};

/// Smoothed values and first derivatives of y(t), both with the size of t.
struct SmoothedSignal {
  std::vector<double> value;
  std::vector<double> derivative;
};

/// Fits every sample's local polynomial. t strictly increasing, y.size() == t.size()
/// >= degree + 1, degree in 1..7. Throws std::invalid_argument on sizes or options
/// out of range.
SmoothedSignal savitzky_golay(const std::vector<double>& t, const std::vector<double>& y,
                              const SavitzkyGolaySettings& options = {});

/// The local polynomial fits evaluated at other times `at` (each within or near
/// the samples' span): at each at_i, the samples with |t - at_i| <= half_window_s
/// (widened to the nearest degree + 2 where sparse). Same rules and errors.
SmoothedSignal savitzky_golay_at(const std::vector<double>& t, const std::vector<double>& y,
                                 const std::vector<double>& at,
                                 const SavitzkyGolaySettings& options = {});

}  // namespace formtune::identification
