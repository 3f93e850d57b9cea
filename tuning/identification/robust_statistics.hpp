// Robust statistics of the identification: the robust loss as a residual
// transform, medians, the MAD noise scale and the model-free noise estimate.
// Internal to formtune::identification.
#pragma once

#include <cmath>
#include <vector>

#include "formtune/tuning/identification/identification.hpp"

namespace formtune::identification::detail {

// Robust loss as a residual transform: r -> rho-root(r) with rho-root(r)^2 =
// rho(r^2), so that the sum of squares Ceres minimizes is the robust cost with
// one term per sample and channel (a Ceres LossFunction would act on a whole
// residual block, i.e. a whole simulated segment). C^1 for Huber, smooth for Cauchy.
template <typename T>
T robustify(const T& r, Loss loss, double c) {
  using std::log;
  using std::sqrt;
  if (loss == Loss::kHuber) {
    if (r <= T(c) && r >= T(-c)) return r;
    const T a = r > T(0.0) ? r : T(-r);
    const T v = sqrt(2.0 * c * a - c * c);
    return r > T(0.0) ? v : T(-v);
  }
  if (loss == Loss::kCauchy) {
    const T s = r * r / (c * c);
    if (s < T(1e-12)) return r;
    const T v = c * sqrt(log(1.0 + s));
    return r > T(0.0) ? v : T(-v);
  }
  return r;
}

double median(std::vector<double> v);

// 1.4826 × median absolute deviation: the standard deviation for Gaussian data,
// unmoved by a minority of outliers. Floored so that noise-free logs still give
// finite weights.
double robust_sigma(const std::vector<double>& r);

// Noise of a smoothly varying signal from its deviation from the linear
// interpolation of its neighbours (valid for irregular sampling): with
// e = y_k - (b y_{k-1} + a y_{k+1}), var e = sigma^2 (1 + a^2 + b^2).
// Appends one normalized deviation per interior sample to `out`.
void interpolation_noise(const std::vector<double>& t, const std::vector<double>& y,
                         std::vector<double>& out);

}  // namespace formtune::identification::detail
