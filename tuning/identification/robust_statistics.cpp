#include "formtune/tuning/identification/robust_statistics.hpp"

#include <algorithm>

namespace formtune::identification::detail {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + mid));
  return m;
}

double robust_sigma(const std::vector<double>& r) {
  const double m = median(r);
  std::vector<double> d(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) d[i] = std::abs(r[i] - m);
  return std::max(1.4826 * median(std::move(d)), 1e-9);
}

void interpolation_noise(const std::vector<double>& t, const std::vector<double>& y,
                         std::vector<double>& out) {
  for (std::size_t k = 1; k + 1 < t.size(); ++k) {
    const double a = (t[k] - t[k - 1]) / (t[k + 1] - t[k - 1]);
    const double b = 1.0 - a;
    const double e = y[k] - (b * y[k - 1] + a * y[k + 1]);
    out.push_back(e / std::sqrt(1.0 + a * a + b * b));
  }
}

}  // namespace formtune::identification::detail
