#include "formtune/tuning/identification/fit_quality.hpp"

#include "formtune/tuning/identification/adequacy.hpp"

#include <algorithm>
#include <cmath>

namespace formtune::identification::detail {

ChannelFit channel_fit(const std::vector<double>& r, const std::vector<double>& y, double noise) {
  ChannelFit c;
  if (r.empty()) return c;
  double sum = 0.0, sq = 0.0, ym = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    sum += r[i];
    sq += r[i] * r[i];
    c.max_abs = std::max(c.max_abs, std::abs(r[i]));
    ym += y[i];
    if (std::abs(r[i]) > 4.0 * noise) ++c.outliers;
  }
  const double n = static_cast<double>(r.size());
  c.mean = sum / n;
  c.rms = std::sqrt(sq / n);
  ym /= n;
  double var = 0.0;
  for (double v : y) var += (v - ym) * (v - ym);
  const double sd = std::sqrt(var / n);
  if (sd > 1e-12) c.nrmse_pct = 100.0 * c.rms / sd;
  return c;
}

FitQuality fit_quality(const Identifier& id, const Phi& phi, const std::vector<PreparedLog>& logs,
                       const std::vector<std::array<double, 2>>& x0) {
  FitQuality q;
  std::vector<double> ru, rw, yu, yw;
  for (std::size_t e = 0; e < logs.size(); ++e) {
    const auto& log = *logs[e].log;
    const auto sim = id.simulate(phi, logs[e], x0[e]);
    LogFit lf;
    lf.source = log.source;
    lf.t_s = log.t;
    lf.u_ref = log.u_ref;
    lf.w_ref = log.w_ref;
    lf.u_measured = log.u;
    lf.w_measured = log.w;
    lf.initial_state = Velocity(x0[e][0], x0[e][1]);
    std::vector<double> lu, lw;
    for (std::size_t k = 0; k < log.size(); ++k) {
      lf.u_simulated.push_back(sim[k](0));
      lf.w_simulated.push_back(sim[k](1));
      lu.push_back(sim[k](0) - log.u[k]);
      lw.push_back(sim[k](1) - log.w[k]);
    }
    lf.u = channel_fit(lu, log.u, id.noise_u());
    lf.w = channel_fit(lw, log.w, id.noise_w());
    lf.adequacy = adequacy(lu, lw, log.u_ref, log.w_ref, id.options().adequacy_lags,
                           id.options().adequacy_alpha);
    ru.insert(ru.end(), lu.begin(), lu.end());
    rw.insert(rw.end(), lw.begin(), lw.end());
    yu.insert(yu.end(), log.u.begin(), log.u.end());
    yw.insert(yw.end(), log.w.begin(), log.w.end());
    q.files.push_back(log.source);
    q.samples += log.size();
    q.logs.push_back(std::move(lf));
  }
  q.u = channel_fit(ru, yu, id.noise_u());
  q.w = channel_fit(rw, yw, id.noise_w());
  std::vector<const LogFit*> all;
  for (const auto& l : q.logs) all.push_back(&l);
  // One log: the pooled test is that log's (the same residuals and commands).
  q.adequacy = q.logs.size() == 1
                   ? q.logs.front().adequacy
                   : adequacy(all, id.options().adequacy_lags, id.options().adequacy_alpha);
  return q;
}

}  // namespace formtune::identification::detail
