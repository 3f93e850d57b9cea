// The residuals the identification fits (internal to formtune::identification):
// a prepared log (intervals, RK4 substeps, smoothed velocities), the output-error
// segment functors under a command dead time that simulate the velocity dynamics
// of docs/model.md §1 under the held commands (without a dead time:
// segment_cost.hpp), and the equation-error regressor rows.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "formtune/models/robot.hpp"
#include "formtune/tuning/identification/identification.hpp"
#include "formtune/tuning/identification/log.hpp"
#include "formtune/tuning/identification/log_integrator.hpp"
#include "formtune/tuning/identification/robust_statistics.hpp"
#include "formtune/tuning/identification/savitzky_golay.hpp"

namespace formtune::identification::detail {

// One log as the fit sees it; the log itself is not copied and must outlive it.
struct PreparedLog {
  const IdentificationLog* log = nullptr;
  std::vector<double> dt;     // t_{k+1} - t_k
  std::vector<int> substeps;  // RK4 substeps of each interval (size_substeps)
  double max_step_s = 0.01;   // the longest RK4 substep (size_substeps)
  SmoothedSignal u_s, w_s;    // Savitzky–Golay fits of the measured velocities (smooth)

  explicit PreparedLog(const IdentificationLog& l) : log(&l), dt(l.size() - 1) {
    for (std::size_t k = 0; k + 1 < l.size(); ++k) dt[k] = l.t[k + 1] - l.t[k];
  }
  // The equation-error start and the segment states need the smoothed velocities.
  void smooth(const SavitzkyGolaySettings& options) {
    u_s = savitzky_golay(log->t, log->u, options);
    w_s = savitzky_golay(log->t, log->w, options);
  }
  // RK4 substeps of at most max_step_s in every interval.
  void size_substeps(double h) {
    max_step_s = h;
    substeps.resize(dt.size());
    for (std::size_t k = 0; k < dt.size(); ++k) substeps[k] = substep_count(dt[k], h);
  }
};

struct Weights {
  double u = 1.0, w = 1.0;  // 1 / noise standard deviation per channel
};

template <typename T>
PhiT<T> gather(const T* p0, const T* p1, const T* p2, const T* p3, const T* p4, const T* p5) {
  PhiT<T> phi;
  phi << p0[0], p1[0], p2[0], p3[0], p4[0], p5[0];
  return phi;
}

template <typename T>
bool all_finite(const T* r, std::size_t n) {
  using std::isfinite;
  for (std::size_t i = 0; i < n; ++i)
    if (!isfinite(r[i])) return false;
  return true;
}

// ---------------------------------------------------------------------------
// Command dead time d: the robot acts at time s on the command logged at s - d,
// i.e. on the command of the last row j with t_j + d < s (before the first row
// plus d, on the first row's command). Over a log interval [t_k, t_k+1] the
// delayed command changes at every t_j + d inside it, so the interval is
// integrated piece by piece; the piece ends are t_j + d - t_k, differentiable in
// d (a command change at t_j + d = t_k exactly is kept as an empty first piece,
// so that the derivative in d is the one for growing d, also at d = 0).

inline double value_of(double x) { return x; }
template <typename T>
double value_of(const T& x) {
  return x.a;  // ceres::Jet
}

// The row whose command acts at the start of interval a under dead time d_s.
inline std::size_t delayed_command_row(const std::vector<double>& t, std::size_t a, double d_s) {
  std::size_t j =
      static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), t[a] - d_s) - t.begin());
  j = j > 0 ? j - 1 : 0;
  while (j > 0 && !(t[j] + d_s < t[a])) --j;
  while (j + 1 < t.size() && t[j + 1] + d_s < t[a]) ++j;
  return j;
}

// Advances x over interval k under the delayed commands; j is the acting row
// (delayed_command_row at the interval's start) and is moved on.
template <typename T>
VelocityT<T> delayed_interval(const PreparedLog& p, std::size_t k, const PhiT<T>& phi,
                              VelocityT<T> x, const T& d, std::size_t& j) {
  const IdentificationLog& log = *p.log;
  const double dv = value_of(d);
  T start(0.0);
  while (true) {
    const bool change = j + 1 < log.size() && log.t[j + 1] + dv < log.t[k + 1];
    const T end = change ? T(log.t[j + 1] - log.t[k]) + d : T(p.dt[k]);
    const T length = end - start;
    x = rk4_interval<T, T, T>(phi, x, log.u_ref[j], log.w_ref[j], length,
                              substep_count(value_of(length), p.max_step_s));
    if (!change) return x;
    start = end;
    ++j;
  }
}

// Simulates samples [a, b] of a log from x0 under a command dead time d, writing
// measured-minus-simulated residuals for samples a .. b-1 (normalized,
// robustified) and returning the state at sample b.
template <typename T>
VelocityT<T> run_segment_delayed(const PreparedLog& p, std::size_t a, std::size_t b,
                                 const PhiT<T>& phi, VelocityT<T> x, const T& d, const Weights& wt,
                                 Loss loss, double c, T* r) {
  const IdentificationLog& log = *p.log;
  std::size_t j = delayed_command_row(log.t, a, value_of(d));
  for (std::size_t k = a; k < b; ++k) {
    r[0] = robustify<T>((x(0) - log.u[k]) * wt.u, loss, c);
    r[1] = robustify<T>((x(1) - log.w[k]) * wt.w, loss, c);
    r += 2;
    x = delayed_interval<T>(p, k, phi, x, d, j);
  }
  return x;
}

// ShootingSegment with the dead time as a parameter block.
struct DelayedShootingSegment {
  const PreparedLog* p;
  std::size_t a, b;
  Weights wt;
  Loss loss;
  double c, continuity;
  template <typename T>
  bool operator()(const T* p0, const T* p1, const T* p2, const T* p3, const T* p4, const T* p5,
                  const T* s, const T* next, const T* d, T* r) const {
    const PhiT<T> phi = gather(p0, p1, p2, p3, p4, p5);
    const VelocityT<T> x =
        run_segment_delayed<T>(*p, a, b, phi, VelocityT<T>(s[0], s[1]), d[0], wt, loss, c, r);
    T* rc = r + 2 * (b - a);
    rc[0] = (x(0) - next[0]) * (wt.u * continuity);
    rc[1] = (x(1) - next[1]) * (wt.w * continuity);
    return all_finite(r, 2 * (b - a) + 2);
  }
  int residuals() const { return static_cast<int>(2 * (b - a) + 2); }
};

// FinalSegment with the dead time as a parameter block.
struct DelayedFinalSegment {
  const PreparedLog* p;
  std::size_t a, b;
  Weights wt;
  Loss loss;
  double c;
  template <typename T>
  bool operator()(const T* p0, const T* p1, const T* p2, const T* p3, const T* p4, const T* p5,
                  const T* s, const T* d, T* r) const {
    const PhiT<T> phi = gather(p0, p1, p2, p3, p4, p5);
    const VelocityT<T> x =
        run_segment_delayed<T>(*p, a, b, phi, VelocityT<T>(s[0], s[1]), d[0], wt, loss, c, r);
    T* rl = r + 2 * (b - a);
    rl[0] = robustify<T>((x(0) - p->log->u[b]) * wt.u, loss, c);
    rl[1] = robustify<T>((x(1) - p->log->w[b]) * wt.w, loss, c);
    return all_finite(r, 2 * (b - a) + 2);
  }
  int residuals() const { return static_cast<int>(2 * (b - a) + 2); }
};

// ---------------------------------------------------------------------------
// Equation-error rows: u_ref = phi1 udot - phi3 w^2 + phi4 u and
// w_ref = phi2 wdot + phi5 u w + phi6 w, all from the Savitzky–Golay fits.
struct RegressorRows {
  std::vector<double> ud, w2, u, ur, wd, uw, w, wr;
  std::size_t size() const { return ud.size(); }
};

// Rows [a, b) of the regressor.
struct EquationErrorChunk {
  const RegressorRows* rows;
  std::size_t a, b;
  Weights wt;
  Loss loss;
  double c;
  template <typename T>
  bool operator()(const T* p0, const T* p1, const T* p2, const T* p3, const T* p4, const T* p5,
                  T* r) const {
    const RegressorRows& x = *rows;
    for (std::size_t k = a; k < b; ++k, r += 2) {
      r[0] = robustify<T>((p0[0] * x.ud[k] - p2[0] * x.w2[k] + p3[0] * x.u[k] - x.ur[k]) * wt.u,
                          loss, c);
      r[1] = robustify<T>((p1[0] * x.wd[k] + p4[0] * x.uw[k] + p5[0] * x.w[k] - x.wr[k]) * wt.w,
                          loss, c);
    }
    return true;
  }
  int residuals() const { return static_cast<int>(2 * (b - a)); }
};

}  // namespace formtune::identification::detail
