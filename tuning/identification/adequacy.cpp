#include "formtune/tuning/identification/adequacy.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>

namespace formtune::identification::detail {
namespace {

struct Series {
  const std::vector<double>* ru;
  const std::vector<double>* rw;
  const std::vector<double>* ur;
  const std::vector<double>* wr;
};

std::vector<double> demeaned(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m += x;
  m /= static_cast<double>(std::max<std::size_t>(v.size(), 1));
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] - m;
  return out;
}

// sum over the logs of sum_i a_i b_{i-lag} (lags within each log only).
double lagged_sum(const std::vector<std::vector<double>>& a,
                  const std::vector<std::vector<double>>& b, int lag) {
  double s = 0.0;
  for (std::size_t e = 0; e < a.size(); ++e) {
    const auto& x = a[e];
    const auto& y = b[e];
    const long n = static_cast<long>(x.size());
    for (long i = std::max(0L, static_cast<long>(lag)); i < n && i - lag < n; ++i)
      s += x[i] * y[i - lag];
  }
  return s;
}

// lagged_sum for the lags first .. first + count - 1, into out. Each lag's sum
// is added in lagged_sum's order (logs in turn, i ascending), so the values are
// lagged_sum's bit for bit; four lags share one pass over their common range,
// four independent chains of additions instead of one (a sum over a long log
// is bound by the latency of its additions).
void lagged_sums(const std::vector<std::vector<double>>& a,
                 const std::vector<std::vector<double>>& b, int first, int count, double* out) {
  int j = 0;
  for (; j + 4 <= count; j += 4) {
    double s[4] = {0.0, 0.0, 0.0, 0.0};
    const long l0 = first + j;
    for (std::size_t e = 0; e < a.size(); ++e) {
      const double* x = a[e].data();
      const double* y = b[e].data();
      const long n = static_cast<long>(a[e].size());
      // Lag l covers i in [max(0, l), min(n, n + l)).
      auto lo = [&](long l) { return std::max(0L, l); };
      auto hi = [&](long l) { return std::min(n, n + l); };
      const long common_lo = lo(l0 + 3), common_hi = hi(l0);
      if (common_lo >= common_hi) {
        for (int k = 0; k < 4; ++k)
          for (long i = lo(l0 + k); i < hi(l0 + k); ++i) s[k] += x[i] * y[i - (l0 + k)];
        continue;
      }
      for (int k = 0; k < 4; ++k)
        for (long i = lo(l0 + k); i < common_lo; ++i) s[k] += x[i] * y[i - (l0 + k)];
      for (long i = common_lo; i < common_hi; ++i) {
        const double xi = x[i];
        const double* yi = y + i - l0;  // yi[-k] = y[i - (l0 + k)]
        s[0] += xi * yi[0];
        s[1] += xi * yi[-1];
        s[2] += xi * yi[-2];
        s[3] += xi * yi[-3];
      }
      for (int k = 0; k < 4; ++k)
        for (long i = common_hi; i < hi(l0 + k); ++i) s[k] += x[i] * y[i - (l0 + k)];
    }
    for (int k = 0; k < 4; ++k) out[j + k] = s[k];
  }
  for (; j < count; ++j) out[j] = lagged_sum(a, b, first + j);
}

// One channel's autocorrelations, their Ljung-Box statistic and each lag's
// p-value; the verdict (rejected_lags, white) is holm()'s, over both channels.
Whiteness whiteness(const std::vector<std::vector<double>>& e, std::size_t n, int lags,
                    double band) {
  Whiteness w;
  const double c0 = lagged_sum(e, e, 0);
  const double dn = static_cast<double>(n);
  std::vector<double> sums(static_cast<std::size_t>(lags));
  lagged_sums(e, e, 1, lags, sums.data());
  for (int k = 1; k <= lags; ++k) {
    const double r = c0 > 0.0 ? sums[k - 1] / c0 : 0.0;
    w.autocorrelation.push_back(r);
    if (std::abs(r) > band) ++w.lags_outside_band;
    w.ljung_box_q += r * r / (dn - k);
    // Under white noise r_k is N(0, (n - k) / (n (n + 2))), the variance
    // Ljung-Box weights by, so the z_k^2 sum to Q; two-sided p-value.
    const double z = r / std::sqrt((dn - k) / (dn * (dn + 2.0)));
    w.lag_p_values.push_back(std::erfc(std::abs(z) / std::sqrt(2.0)));
  }
  w.ljung_box_q *= dn * (dn + 2.0);
  w.p_value = chi_square_upper_tail(w.ljung_box_q, lags);
  return w;
}

// Holm's step-down test of the family "r_k = 0" over the lags 1..L of both
// channels (m = 2L hypotheses) at level alpha: sorted by p-value, the i-th
// (0-based) is rejected while p_(i) <= alpha / (m - i); the first that is not
// stops it. The family-wise error (a white residual called not white) is at
// most alpha whatever the dependence between the tests. Fills each channel's
// rejected_lags and white, and the verdict's adjusted p-value min(1, m p_(0)).
void holm(Adequacy& a, double alpha) {
  struct Test {
    double p;
    Whiteness* channel;
    const char* name;
    int lag;
  };
  std::vector<Test> tests;
  for (auto [channel, name] : {std::pair{&a.u, "u"}, std::pair{&a.w, "w"}})
    for (std::size_t k = 0; k < channel->lag_p_values.size(); ++k)
      tests.push_back({channel->lag_p_values[k], channel, name, static_cast<int>(k) + 1});
  // Ties in the order of u before w, lag ascending, so the verdict is reproducible.
  std::stable_sort(tests.begin(), tests.end(),
                   [](const Test& x, const Test& y) { return x.p < y.p; });
  const std::size_t m = tests.size();
  a.hypotheses = static_cast<int>(m);
  if (m == 0) return;
  a.p_value = std::min(1.0, static_cast<double>(m) * tests.front().p);
  a.p_value_channel = tests.front().name;
  a.p_value_lag = tests.front().lag;
  for (std::size_t i = 0; i < m && tests[i].p <= alpha / static_cast<double>(m - i); ++i)
    tests[i].channel->rejected_lags.push_back(tests[i].lag);
  for (Whiteness* channel : {&a.u, &a.w}) {
    std::sort(channel->rejected_lags.begin(), channel->rejected_lags.end());
    channel->white = channel->rejected_lags.empty();
  }
}

// Ljung's test (System Identification, 2nd ed., §16.6): under independence of
// a white residual and the command, the cross-correlations r = (r_-L .. r_L)
// have covariance P / n with P the command's autocorrelation (Toeplitz) matrix,
// so S = n r^T P^-1 r is chi-square with 2L + 1 degrees of freedom whatever the
// command's colour (a plain n sum r^2 would reject far too often for a slowly
// varying command).
// A command's sums c_i c_{i-k} for k = 0 .. 2 lags (its autocorrelations, shared
// by the residual channels it is tested against).
std::vector<double> command_sums(const std::vector<std::vector<double>>& c, int lags) {
  std::vector<double> sums(static_cast<std::size_t>(2 * lags + 1));
  lagged_sums(c, c, 0, 2 * lags + 1, sums.data());
  return sums;
}

CrossCorrelation cross(const std::vector<std::vector<double>>& e,
                       const std::vector<std::vector<double>>& c, const std::vector<double>& c_sums,
                       std::size_t n, int lags, double level, const char* residual,
                       const char* command) {
  CrossCorrelation x;
  x.residual = residual;
  x.command = command;
  const double ee = lagged_sum(e, e, 0), cc = c_sums[0];
  const double den = std::sqrt(ee * cc);
  const int m = 2 * lags + 1;
  Eigen::VectorXd r(m);
  std::vector<double> sums(static_cast<std::size_t>(m));
  lagged_sums(e, c, -lags, m, sums.data());
  for (int l = -lags; l <= lags; ++l) {
    // lag l > 0: e_i against c_{i-l}, the command l samples earlier.
    const double v = den > 0.0 ? sums[l + lags] / den : 0.0;
    r(l + lags) = v;
    x.values.push_back(v);
    if (std::abs(v) > x.max_abs) {
      x.max_abs = std::abs(v);
      x.max_lag = l;
    }
  }
  if (!(den > 0.0)) return x;  // a constant command: nothing to correlate with
  Eigen::MatrixXd P(m, m);
  std::vector<double> rho(m);
  for (int k = 0; k < m; ++k) rho[k] = c_sums[k] / cc;
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) P(a, b) = rho[std::abs(a - b)];
  // A ridge keeps a slowly varying command's nearly singular P invertible; it
  // only makes the test more conservative.
  P.diagonal().array() += 1e-6;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(P);
  if (ldlt.info() != Eigen::Success) return x;
  x.statistic = static_cast<double>(n) * r.dot(ldlt.solve(r));
  x.p_value = chi_square_upper_tail(x.statistic, m);
  x.uncorrelated = x.p_value >= level;
  return x;
}

Adequacy adequacy_of(const std::vector<Series>& series, int lags, double alpha) {
  Adequacy a;
  a.alpha = alpha;
  std::vector<std::vector<double>> eu, ew, cu, cw;
  std::size_t shortest = series.empty() ? 0 : series.front().ru->size();
  for (const auto& s : series) {
    eu.push_back(demeaned(*s.ru));
    ew.push_back(demeaned(*s.rw));
    cu.push_back(demeaned(*s.ur));
    cw.push_back(demeaned(*s.wr));
    a.samples += s.ru->size();
    shortest = std::min(shortest, s.ru->size());
  }
  if (a.samples < 3) return a;
  a.lags = std::max(1, std::min(lags, static_cast<int>(shortest / 4)));
  a.band = 1.96 / std::sqrt(static_cast<double>(a.samples));
  // Whiteness: Holm over every lag of both channels at level alpha.
  a.u = whiteness(eu, a.samples, a.lags, a.band);
  a.w = whiteness(ew, a.samples, a.lags, a.band);
  holm(a, alpha);
  a.white = a.u.white && a.w.white;
  // Commands: Bonferroni, each pair's joint test at alpha / 4.
  const std::vector<double> su = command_sums(cu, a.lags), sw = command_sums(cw, a.lags);
  a.cross.push_back(cross(eu, cu, su, a.samples, a.lags, alpha / 4.0, "u", "u_ref"));
  a.cross.push_back(cross(eu, cw, sw, a.samples, a.lags, alpha / 4.0, "u", "w_ref"));
  a.cross.push_back(cross(ew, cu, su, a.samples, a.lags, alpha / 4.0, "w", "u_ref"));
  a.cross.push_back(cross(ew, cw, sw, a.samples, a.lags, alpha / 4.0, "w", "w_ref"));
  a.uncorrelated_with_commands = std::all_of(
      a.cross.begin(), a.cross.end(), [](const CrossCorrelation& c) { return c.uncorrelated; });
  return a;
}

}  // namespace

double chi_square_upper_tail(double x, double dof) {
  if (!(x > 0.0)) return 1.0;
  if (!std::isfinite(x)) return 0.0;
  return boost::math::cdf(
      boost::math::complement(boost::math::chi_squared_distribution<double>(dof), x));
}

Adequacy adequacy(const std::vector<double>& ru, const std::vector<double>& rw,
                  const std::vector<double>& u_ref, const std::vector<double>& w_ref, int lags,
                  double alpha) {
  return adequacy_of({Series{&ru, &rw, &u_ref, &w_ref}}, lags, alpha);
}

Adequacy adequacy(const std::vector<const LogFit*>& logs, int lags, double alpha) {
  // The residuals are simulated - measured; kept per log so that no lag spans two logs.
  std::vector<std::vector<double>> ru(logs.size()), rw(logs.size());
  std::vector<Series> series;
  for (std::size_t e = 0; e < logs.size(); ++e) {
    const LogFit& l = *logs[e];
    for (std::size_t k = 0; k < l.t_s.size(); ++k) {
      ru[e].push_back(l.u_simulated[k] - l.u_measured[k]);
      rw[e].push_back(l.w_simulated[k] - l.w_measured[k]);
    }
  }
  for (std::size_t e = 0; e < logs.size(); ++e)
    series.push_back({&ru[e], &rw[e], &logs[e]->u_ref, &logs[e]->w_ref});
  return adequacy_of(series, lags, alpha);
}

}  // namespace formtune::identification::detail
