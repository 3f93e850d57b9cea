#include "formtune/tuning/identification/identification.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <thread>

#include "formtune/models/errors.hpp"
#include "formtune/tuning/identification/log_integrator.hpp"

namespace formtune::identification {

const char* method_name(Method m) {
  return m == Method::kOutputError ? "output-error" : "equation-error";
}

const char* loss_name(Loss l) {
  switch (l) {
    case Loss::kHuber: return "huber";
    case Loss::kCauchy: return "cauchy";
    case Loss::kNone: break;
  }
  return "none";
}

double default_loss_scale(Loss l) {
  switch (l) {
    case Loss::kHuber: return 1.345;
    case Loss::kCauchy: return 2.385;
    case Loss::kNone: break;
  }
  return 0.0;
}

void IdentificationOptions::validate() const {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    std::ostringstream msg;
    msg << "identification option " << field << " = " << value << ": " << rule;
    throw InputError(msg.str());
  };
  for (int i = 0; i < 6; ++i) {
    if (fixed[i] && !std::isfinite(*fixed[i])) fail(std::string("fix ") + kPhiNames[i], *fixed[i], "must be finite");
    if (fixed[i] && i < 2 && !(*fixed[i] > 0.0)) fail(std::string("fix ") + kPhiNames[i], *fixed[i], "must be > 0");
    if (!std::isfinite(initial_guess[i])) fail("initial_guess", initial_guess[i], "must be finite");
  }
  if (!(initial_guess[0] > 0.0) || !(initial_guess[1] > 0.0))
    fail("initial_guess phi1/phi2", std::min(initial_guess[0], initial_guess[1]), "must be > 0");
  if (!(loss_scale >= 0.0) || !std::isfinite(loss_scale)) fail("loss_scale", loss_scale, "must be >= 0 (0 = default)");
  if (!(shooting_segment_s > 0.0)) fail("shooting_segment_s", shooting_segment_s, "must be > 0");
  if (!(continuity_weight > 0.0)) fail("continuity_weight", continuity_weight, "must be > 0");
  if (!(max_step_s > 0.0)) fail("max_step_s", max_step_s, "must be > 0");
  if (derivative.degree < 1 || derivative.degree > 5) fail("derivative.degree", derivative.degree, "must be in 1..5");
  if (!(derivative.half_window_s > 0.0)) fail("derivative.half_window_s", derivative.half_window_s, "must be > 0");
  if (max_iterations <= 0) fail("max_iterations", max_iterations, "must be > 0");
  if (num_threads < 0) fail("num_threads", num_threads, "must be >= 0");
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) fail("rank_tolerance", rank_tolerance, "must be in (0, 1)");
}

namespace {

using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------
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

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + mid));
  return m;
}

// 1.4826 × median absolute deviation: the standard deviation for Gaussian data,
// unmoved by a minority of outliers. Floored so that noise-free logs still give
// finite weights.
double robust_sigma(const std::vector<double>& r) {
  const double m = median(r);
  std::vector<double> d(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) d[i] = std::abs(r[i] - m);
  return std::max(1.4826 * median(std::move(d)), 1e-9);
}

// Noise of a smoothly varying signal from its deviation from the linear
// interpolation of its neighbours (valid for irregular sampling): with
// e = y_k - (b y_{k-1} + a y_{k+1}), var e = sigma^2 (1 + a^2 + b^2).
void interpolation_noise(const std::vector<double>& t, const std::vector<double>& y,
                         std::vector<double>& out) {
  for (std::size_t k = 1; k + 1 < t.size(); ++k) {
    const double a = (t[k] - t[k - 1]) / (t[k + 1] - t[k - 1]);
    const double b = 1.0 - a;
    const double e = y[k] - (b * y[k - 1] + a * y[k + 1]);
    out.push_back(e / std::sqrt(1.0 + a * a + b * b));
  }
}

// ---------------------------------------------------------------------------
struct PreparedLog {
  const IdentificationLog* log = nullptr;
  std::vector<double> dt;      // t_{k+1} - t_k
  std::vector<int> substeps;   // RK4 substeps of each interval
  SmoothedSignal u_s, w_s;     // Savitzky–Golay fits of the measured velocities
};

struct Weights {
  double u = 1.0, w = 1.0;  // 1 / noise standard deviation per channel
};

// Simulates samples [a, b] of a log from x0, writing measured-minus-simulated
// residuals for samples a .. b-1 (normalized, robustified) and returning the state
// at sample b.
template <typename T>
VelocityT<T> run_segment(const PreparedLog& p, std::size_t a, std::size_t b, const PhiT<T>& phi,
                         VelocityT<T> x, const Weights& wt, Loss loss, double c, T* r) {
  const IdentificationLog& log = *p.log;
  for (std::size_t k = a; k < b; ++k) {
    r[0] = robustify<T>((x(0) - log.u[k]) * wt.u, loss, c);
    r[1] = robustify<T>((x(1) - log.w[k]) * wt.w, loss, c);
    r += 2;
    x = rk4_interval<T, T>(phi, x, log.u_ref[k], log.w_ref[k], p.dt[k], p.substeps[k]);
  }
  return x;
}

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

// Samples [a, b] with b the first sample of the next segment: measurement
// residuals on a .. b-1 and a weighted continuity residual x(t_b) - s_next.
struct ShootingSegment {
  const PreparedLog* p;
  std::size_t a, b;
  Weights wt;
  Loss loss;
  double c, continuity;
  template <typename T>
  bool operator()(const T* p0, const T* p1, const T* p2, const T* p3, const T* p4, const T* p5,
                  const T* s, const T* next, T* r) const {
    const PhiT<T> phi = gather(p0, p1, p2, p3, p4, p5);
    const VelocityT<T> x = run_segment<T>(*p, a, b, phi, VelocityT<T>(s[0], s[1]), wt, loss, c, r);
    T* rc = r + 2 * (b - a);
    rc[0] = (x(0) - next[0]) * (wt.u * continuity);
    rc[1] = (x(1) - next[1]) * (wt.w * continuity);
    return all_finite(r, 2 * (b - a) + 2);
  }
  int residuals() const { return static_cast<int>(2 * (b - a) + 2); }
};

// Samples [a, b] ending the log: measurement residuals on all of them.
struct FinalSegment {
  const PreparedLog* p;
  std::size_t a, b;
  Weights wt;
  Loss loss;
  double c;
  template <typename T>
  bool operator()(const T* p0, const T* p1, const T* p2, const T* p3, const T* p4, const T* p5,
                  const T* s, T* r) const {
    const PhiT<T> phi = gather(p0, p1, p2, p3, p4, p5);
    const VelocityT<T> x = run_segment<T>(*p, a, b, phi, VelocityT<T>(s[0], s[1]), wt, loss, c, r);
    T* rl = r + 2 * (b - a);
    rl[0] = robustify<T>((x(0) - p->log->u[b]) * wt.u, loss, c);
    rl[1] = robustify<T>((x(1) - p->log->w[b]) * wt.w, loss, c);
    return all_finite(r, 2 * (b - a) + 2);
  }
  int residuals() const { return static_cast<int>(2 * (b - a) + 2); }
};

// Equation-error rows [a, b): u_ref = phi1 udot - phi3 w^2 + phi4 u and
// w_ref = phi2 wdot + phi5 u w + phi6 w, all from the Savitzky–Golay fits.
struct RegressorRows {
  std::vector<double> ud, w2, u, ur, wd, uw, w, wr;
  std::size_t size() const { return ud.size(); }
};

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
      r[0] = robustify<T>((p0[0] * x.ud[k] - p2[0] * x.w2[k] + p3[0] * x.u[k] - x.ur[k]) * wt.u, loss, c);
      r[1] = robustify<T>((p1[0] * x.wd[k] + p4[0] * x.uw[k] + p5[0] * x.w[k] - x.wr[k]) * wt.w, loss, c);
    }
    return true;
  }
  int residuals() const { return static_cast<int>(2 * (b - a)); }
};

// ---------------------------------------------------------------------------
class Monitor : public ceres::IterationCallback {
 public:
  Monitor(const IdentificationOptions& o, std::string stage, Clock::time_point start, bool& interrupted)
      : options_(o), stage_(std::move(stage)), start_(start), interrupted_(interrupted) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (options_.progress)
      options_.progress({stage_, s.iteration, s.cost,
                         std::chrono::duration<double>(Clock::now() - start_).count()});
    if (options_.stop && options_.stop->load()) {
      interrupted_ = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const IdentificationOptions& options_;
  std::string stage_;
  Clock::time_point start_;
  bool& interrupted_;
};

ceres::Problem::Options problem_options() {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  return o;
}

// The identification state shared by the stages.
class Identifier {
 public:
  Identifier(const std::vector<IdentificationLog>& logs, const IdentificationOptions& options)
      : options_(options), start_(Clock::now()) {
    threads_ = options.num_threads > 0 ? options.num_threads
                                       : std::max(1u, std::thread::hardware_concurrency());
    scale_ = options.loss_scale > 0.0 ? options.loss_scale : default_loss_scale(options.loss);
    for (const auto& log : logs) {
      PreparedLog p;
      p.log = &log;
      p.dt.resize(log.size() - 1);
      for (std::size_t k = 0; k + 1 < log.size(); ++k) p.dt[k] = log.t[k + 1] - log.t[k];
      p.u_s = savitzky_golay(log.t, log.u, options.derivative);
      p.w_s = savitzky_golay(log.t, log.w, options.derivative);
      prepared_.push_back(std::move(p));
    }
    for (int i = 0; i < 6; ++i) phi_[i] = options.fixed[i] ? *options.fixed[i] : options.initial_guess[i];
    // Noise estimates before any model is fitted.
    std::vector<double> eu, ew;
    for (const auto& log : logs) {
      interpolation_noise(log.t, log.u, eu);
      interpolation_noise(log.t, log.w, ew);
    }
    noise_u_ = robust_sigma(eu);
    noise_w_ = robust_sigma(ew);
  }

  Phi phi() const { return Eigen::Map<const Phi>(phi_); }
  bool interrupted() const { return interrupted_; }
  bool stopped() const { return interrupted_ || (options_.stop && options_.stop->load()); }
  std::vector<SolverStage>& stages() { return stages_; }
  double noise_u() const { return noise_u_; }
  double noise_w() const { return noise_w_; }

  // ---- equation error -------------------------------------------------------
  void equation_error() {
    RegressorRows rows;
    const double h = options_.derivative.half_window_s;
    for (const auto& p : prepared_) {
      const IdentificationLog& log = *p.log;
      const std::size_t n = log.size();
      // The polynomial fits assume smooth velocities; across a jump of the held
      // command udot (or wdot) jumps, and the fit smears it. Rows whose window
      // holds a command change larger than 2% of that command's range are left
      // out (unless that would leave too few); slowly varying commands stay in.
      auto range = [](const std::vector<double>& v) {
        const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
        return *hi - *lo;
      };
      const double tol_u = 0.02 * range(log.u_ref), tol_w = 0.02 * range(log.w_ref);
      std::vector<char> smooth(n, 1);
      std::size_t lo = 0, hi = 0;
      for (std::size_t k = 0; k < n; ++k) {
        while (log.t[k] - log.t[lo] > h) ++lo;
        if (hi < k) hi = k;
        while (hi + 1 < n && log.t[hi + 1] - log.t[k] <= h) ++hi;
        // Commands held from t_j to t_j+1: those of rows lo-1 .. hi act in the window.
        const std::size_t a = lo > 0 ? lo - 1 : 0;
        for (std::size_t j = a; j < hi && smooth[k]; ++j)
          if (std::abs(log.u_ref[j + 1] - log.u_ref[j]) > tol_u ||
              std::abs(log.w_ref[j + 1] - log.w_ref[j]) > tol_w)
            smooth[k] = 0;
      }
      const std::size_t kept = static_cast<std::size_t>(std::count(smooth.begin(), smooth.end(), 1));
      // Where the commands are (nearly) constant over the window they are used
      // as they are; if too few such rows remain, every row is used and the
      // commands are smoothed by the same filter as the velocities, so the two
      // sides of the regression see the same smoothing.
      SmoothedSignal ur{log.u_ref, {}}, wr{log.w_ref, {}};
      if (kept < n / 5) {
        std::fill(smooth.begin(), smooth.end(), 1);
        ur = savitzky_golay(log.t, log.u_ref, options_.derivative);
        wr = savitzky_golay(log.t, log.w_ref, options_.derivative);
      }
      for (std::size_t k = 0; k < n; ++k) {
        // Skip samples next to a gap in the log: their fit is not a local one.
        const bool left = k > 0 && log.t[k] - log.t[k - 1] <= h;
        const bool right = k + 1 < n && log.t[k + 1] - log.t[k] <= h;
        if (!(left && right) || !smooth[k]) continue;
        const double u = p.u_s.value[k], w = p.w_s.value[k];
        rows.ud.push_back(p.u_s.derivative[k]);
        rows.w2.push_back(w * w);
        rows.u.push_back(u);
        rows.ur.push_back(ur.value[k]);
        rows.wd.push_back(p.w_s.derivative[k]);
        rows.uw.push_back(u * w);
        rows.w.push_back(w);
        rows.wr.push_back(wr.value[k]);
      }
    }
    // As the start of output error, ~20000 rows are plenty (the estimate is only
    // a starting point); the equation-error method itself uses every row.
    if (options_.method == Method::kOutputError && rows.size() > 40000) {
      const std::size_t stride = rows.size() / 20000;
      RegressorRows thin;
      for (std::size_t k = 0; k < rows.size(); k += stride) {
        thin.ud.push_back(rows.ud[k]);
        thin.w2.push_back(rows.w2[k]);
        thin.u.push_back(rows.u[k]);
        thin.ur.push_back(rows.ur[k]);
        thin.wd.push_back(rows.wd[k]);
        thin.uw.push_back(rows.uw[k]);
        thin.w.push_back(rows.w[k]);
        thin.wr.push_back(rows.wr[k]);
      }
      rows = std::move(thin);
    }
    if (rows.size() < 4) {
      // Too sparse for a local derivative anywhere: keep the start values.
      ee_rows_ = 0;
      return;
    }
    ee_rows_ = rows.size();
    // Pass 1 plain least squares with unit weights; pass 2 with weights (and the
    // robust loss) from the robust scale of the pass-1 residuals.
    Weights wt;
    for (int pass = 0; pass < 2; ++pass) {
      const Loss loss = pass == 0 ? Loss::kNone : options_.loss;
      auto problem = std::make_unique<ceres::Problem>(problem_options());
      add_phi_blocks(*problem);
      const std::size_t chunk = 2000;
      for (std::size_t a = 0; a < rows.size(); a += chunk) {
        auto* f = new EquationErrorChunk{&rows, a, std::min(rows.size(), a + chunk), wt, loss, scale_};
        problem->AddResidualBlock(
            new ceres::AutoDiffCostFunction<EquationErrorChunk, ceres::DYNAMIC, 1, 1, 1, 1, 1, 1>(
                f, f->residuals()),
            nullptr, phi_ptrs());
      }
      solve(*problem, pass == 0 ? "equation error (unweighted)" : "equation error (weighted)",
            /*dense=*/true);
      // Residual scales of the equation errors for the next pass.
      std::vector<double> ru(rows.size()), rw(rows.size());
      for (std::size_t k = 0; k < rows.size(); ++k) {
        ru[k] = phi_[0] * rows.ud[k] - phi_[2] * rows.w2[k] + phi_[3] * rows.u[k] - rows.ur[k];
        rw[k] = phi_[1] * rows.wd[k] + phi_[4] * rows.uw[k] + phi_[5] * rows.w[k] - rows.wr[k];
      }
      wt = Weights{1.0 / robust_sigma(ru), 1.0 / robust_sigma(rw)};
      ee_weights_ = wt;
      if (stopped()) break;
    }
    rows_ = std::move(rows);
  }

  // Whether the last solve converged to a stable robot with time constants in
  // [1 ms, 100 s], coupling terms below 10 and phi1, phi2 off their bounds.
  bool plausible() const {
    if (!last_converged_) return false;
    for (int c = 0; c < 2; ++c) {
      const int inertia = c, coupling = c == 0 ? 2 : 4, damping = c == 0 ? 3 : 5;
      const double tau = phi_[inertia] / phi_[damping];
      if (!(phi_[damping] > 0.0 && tau >= 1e-3 && tau <= 100.0 && std::abs(phi_[coupling]) < 10.0 &&
            phi_[inertia] > 1e-3))
        return false;
    }
    return true;
  }

  // A start the output-error fit can integrate: a channel whose equation-error
  // estimate is not a stable first-order lag with a time constant in
  // [1 ms, 100 s] starts from the initial guess instead.
  void sanitize_start() {
    for (int c = 0; c < 2; ++c) {
      const int inertia = c, coupling = c == 0 ? 2 : 4, damping = c == 0 ? 3 : 5;
      const double tau = phi_[inertia] / phi_[damping];
      if (phi_[damping] > 0.0 && tau >= 1e-3 && tau <= 100.0 && std::abs(phi_[coupling]) < 10.0)
        continue;
      for (int i : {inertia, coupling, damping})
        if (!options_.fixed[i]) phi_[i] = options_.initial_guess[i];
    }
  }

  // Builds the equation-error problem at the current weights (for the covariance).
  std::unique_ptr<ceres::Problem> equation_error_problem() {
    auto problem = std::make_unique<ceres::Problem>(problem_options());
    add_phi_blocks(*problem);
    const std::size_t chunk = 2000;
    for (std::size_t a = 0; a < rows_.size(); a += chunk) {
      auto* f = new EquationErrorChunk{&rows_, a, std::min(rows_.size(), a + chunk), ee_weights_,
                                       options_.loss, scale_};
      problem->AddResidualBlock(
          new ceres::AutoDiffCostFunction<EquationErrorChunk, ceres::DYNAMIC, 1, 1, 1, 1, 1, 1>(
              f, f->residuals()),
          nullptr, phi_ptrs());
    }
    return problem;
  }
  std::size_t equation_error_rows() const { return ee_rows_; }

  // ---- output error -----------------------------------------------------------
  // RK4 substeps from the intervals, and a tenth of the fastest time constant of
  // the current estimate (so a stiff robot is integrated as accurately).
  void size_substeps() {
    double h = options_.max_step_s;
    const double tau_u = phi_[3] != 0.0 ? std::abs(phi_[0] / phi_[3]) : 0.0;
    const double tau_w = phi_[5] != 0.0 ? std::abs(phi_[1] / phi_[5]) : 0.0;
    for (double tau : {tau_u, tau_w})
      if (tau > 0.0) h = std::min(h, tau / 10.0);
    h = std::max(h, 1e-4);
    for (auto& p : prepared_) {
      p.substeps.resize(p.dt.size());
      for (std::size_t k = 0; k < p.dt.size(); ++k) p.substeps[k] = substep_count(p.dt[k], h);
    }
  }

  // The multiple-shooting problem; segment states start from the smoothed
  // measurements the first time and keep their values across rebuilds.
  std::unique_ptr<ceres::Problem> multiple_shooting_problem() {
    size_substeps();
    const Weights wt{1.0 / noise_u_, 1.0 / noise_w_};
    auto problem_ptr = std::make_unique<ceres::Problem>(problem_options());
    ceres::Problem& problem = *problem_ptr;
    add_phi_blocks(problem);
    struct Seg { const PreparedLog* p; std::size_t a, b; double* s; };
    std::vector<Seg> segs;
    const bool fresh = segment_states_.empty();
    std::size_t count = 0;
    for (const auto& p : prepared_) {
      const auto& t = p.log->t;
      const std::size_t n = t.size();
      std::vector<std::size_t> starts{0};
      for (std::size_t k = 1; k + 1 < n; ++k)
        if (t[k] - t[starts.back()] >= options_.shooting_segment_s &&
            t[n - 1] - t[k] >= 0.5 * options_.shooting_segment_s)
          starts.push_back(k);
      for (std::size_t j = 0; j < starts.size(); ++j) {
        const std::size_t a = starts[j];
        const std::size_t b = j + 1 < starts.size() ? starts[j + 1] : n - 1;
        if (fresh) segment_states_.push_back({p.u_s.value[a], p.w_s.value[a]});
        segs.push_back({&p, a, b, nullptr});
        ++count;
      }
    }
    for (std::size_t i = 0; i < segs.size(); ++i) segs[i].s = segment_states_[i].data();
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const Seg& g = segs[i];
      const bool last = i + 1 == segs.size() || segs[i + 1].p != g.p;
      std::vector<double*> blocks = phi_ptrs();
      blocks.push_back(g.s);
      if (!last) {
        blocks.push_back(segs[i + 1].s);
        auto* f = new ShootingSegment{g.p, g.a, g.b, wt, options_.loss, scale_, options_.continuity_weight};
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<ShootingSegment, ceres::DYNAMIC, 1, 1, 1, 1, 1, 1, 2, 2>(
                f, f->residuals()),
            nullptr, blocks);
      } else {
        auto* f = new FinalSegment{g.p, g.a, g.b, wt, options_.loss, scale_};
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<FinalSegment, ceres::DYNAMIC, 1, 1, 1, 1, 1, 1, 2>(
                f, f->residuals()),
            nullptr, blocks);
      }
    }
    first_segment_.clear();
    for (std::size_t i = 0; i < segs.size(); ++i)
      if (i == 0 || segs[i - 1].p != segs[i].p) first_segment_.push_back(i);
    (void)count;
    return problem_ptr;
  }

  // After multiple shooting: each log's first segment state starts single
  // shooting, and the noise is re-estimated from the model's residuals.
  void finish_multiple_shooting() {
    initial_states_.clear();
    for (std::size_t i : first_segment_) initial_states_.push_back(segment_states_[i]);
    reestimate_noise();
    size_substeps();
  }

  void reestimate_noise() {
    std::vector<double> eu, ew;
    const Phi phi = this->phi();
    for (std::size_t e = 0; e < prepared_.size(); ++e) {
      const auto& log = *prepared_[e].log;
      const auto sim = simulate(phi, prepared_[e], initial_states_[e]);
      for (std::size_t k = 0; k < log.size(); ++k) {
        eu.push_back(sim[k](0) - log.u[k]);
        ew.push_back(sim[k](1) - log.w[k]);
      }
    }
    auto finite = [](const std::vector<double>& v) {
      return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    };
    if (!finite(eu) || !finite(ew)) return;  // keep the earlier estimates
    noise_u_ = robust_sigma(eu);
    noise_w_ = robust_sigma(ew);
  }

  // Single shooting over every log (one initial state per log): the exact
  // output-error cost. With phi_constant, only the initial states are free.
  std::unique_ptr<ceres::Problem> single_shooting_problem(std::vector<std::array<double, 2>>& x0,
                                                          const std::vector<PreparedLog>& logs,
                                                          bool phi_constant) {
    auto problem = std::make_unique<ceres::Problem>(problem_options());
    add_phi_blocks(*problem);
    const Weights wt{1.0 / noise_u_, 1.0 / noise_w_};
    for (std::size_t e = 0; e < logs.size(); ++e) {
      std::vector<double*> blocks = phi_ptrs();
      blocks.push_back(x0[e].data());
      auto* f = new FinalSegment{&logs[e], 0, logs[e].log->size() - 1, wt, options_.loss, scale_};
      problem->AddResidualBlock(
          new ceres::AutoDiffCostFunction<FinalSegment, ceres::DYNAMIC, 1, 1, 1, 1, 1, 1, 2>(
              f, f->residuals()),
          nullptr, blocks);
    }
    if (phi_constant)
      for (double* p : phi_ptrs()) problem->SetParameterBlockConstant(p);
    return problem;
  }

  std::unique_ptr<ceres::Problem> output_error_problem() {
    if (initial_states_.size() != prepared_.size()) {
      initial_states_.clear();
      for (const auto& p : prepared_) initial_states_.push_back({p.u_s.value[0], p.w_s.value[0]});
    }
    return single_shooting_problem(initial_states_, prepared_, false);
  }

  void solve(ceres::Problem& problem, const std::string& stage, bool dense) {
    if (stopped()) {
      interrupted_ = true;
      return;
    }
    ceres::Solver::Options o;
    o.linear_solver_type = dense ? ceres::DENSE_QR : ceres::SPARSE_NORMAL_CHOLESKY;
    o.max_num_iterations = options_.max_iterations;
    o.num_threads = threads_;
    o.function_tolerance = 1e-12;
    o.gradient_tolerance = 1e-14;
    o.parameter_tolerance = 1e-12;
    o.logging_type = ceres::SILENT;
    Monitor monitor(options_, stage, start_, interrupted_);
    o.callbacks.push_back(&monitor);
    ceres::Solver::Summary summary;
    ceres::Solve(o, &problem, &summary);
    last_converged_ = summary.termination_type == ceres::CONVERGENCE;
    stages_.push_back({stage, static_cast<int>(summary.iterations.size()) - 1, summary.initial_cost,
                       summary.final_cost,
                       interrupted_ ? std::string("interrupted") : summary.message,
                       summary.total_time_in_seconds});
  }

  std::vector<Velocity> simulate(const Phi& phi, const PreparedLog& p, const std::array<double, 2>& x0) const {
    const IdentificationLog& log = *p.log;
    std::vector<Velocity> out(log.size());
    Velocity x(x0[0], x0[1]);
    for (std::size_t k = 0; k < log.size(); ++k) {
      out[k] = x;
      if (k + 1 < log.size())
        x = rk4_interval<double, double>(phi, x, log.u_ref[k], log.w_ref[k], p.dt[k], p.substeps[k]);
    }
    return out;
  }

  void add_phi_blocks(ceres::Problem& problem) {
    for (int i = 0; i < 6; ++i) {
      problem.AddParameterBlock(&phi_[i], 1);
      if (i < 2) problem.SetParameterLowerBound(&phi_[i], 0, 1e-4);
      if (options_.fixed[i] || held_[i]) problem.SetParameterBlockConstant(&phi_[i]);
    }
  }

  std::vector<double*> phi_ptrs() {
    std::vector<double*> v;
    for (double& p : phi_) v.push_back(&p);
    return v;
  }

  double* phi_data() { return phi_; }
  std::array<bool, 6>& held() { return held_; }
  std::vector<PreparedLog>& prepared() { return prepared_; }
  std::vector<std::array<double, 2>>& initial_states() { return initial_states_; }
  double loss_scale() const { return scale_; }
  const IdentificationOptions& options() const { return options_; }

 private:
  const IdentificationOptions& options_;
  Clock::time_point start_;
  int threads_ = 1;
  double scale_ = 0.0;
  double phi_[6] = {};
  std::array<bool, 6> held_{};
  std::vector<PreparedLog> prepared_;
  std::vector<std::array<double, 2>> segment_states_, initial_states_;
  std::vector<std::size_t> first_segment_;
  RegressorRows rows_;
  std::size_t ee_rows_ = 0;
  Weights ee_weights_;
  double noise_u_ = 1.0, noise_w_ = 1.0;
  bool interrupted_ = false;
  bool last_converged_ = false;
  std::vector<SolverStage> stages_;
};

// ---------------------------------------------------------------------------
// Information matrix of the free phi (nuisance states marginalized by a Schur
// complement) from the Jacobian of the normalized residuals.
struct Information {
  Eigen::MatrixXd S;          // free phi × free phi
  std::vector<int> index;     // free phi → parameter number 0..5
  double cost = 0.0;
  int residuals = 0;
  int parameters = 0;         // free phi + nuisance parameters
};

Information information(ceres::Problem& problem, double* phi, const std::array<bool, 6>& constant) {
  Information info;
  std::vector<double*> all;
  problem.GetParameterBlocks(&all);
  std::vector<double*> blocks;
  for (int i = 0; i < 6; ++i)
    if (!constant[i]) {
      blocks.push_back(&phi[i]);
      info.index.push_back(i);
    }
  const int nphi = static_cast<int>(blocks.size());
  for (double* b : all) {
    if (b >= phi && b < phi + 6) continue;
    if (!problem.IsParameterBlockConstant(b)) blocks.push_back(b);
  }
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = true;
  ceres::CRSMatrix J;
  double cost = 0.0;
  if (!problem.Evaluate(eo, &cost, nullptr, nullptr, &J) || !std::isfinite(cost))
    throw RunFailure("identify: the model's simulation is not finite at the estimate phi = [" +
                     [&] {
                       std::ostringstream s;
                       for (int i = 0; i < 6; ++i) s << (i ? ", " : "") << phi[i];
                       return s.str();
                     }() + "]");
  info.cost = cost;
  info.residuals = J.num_rows;
  info.parameters = J.num_cols;
  // J^T J in blocks: A (phi × phi) and B (phi × nuisance) dense, C (nuisance ×
  // nuisance) sparse — with multiple shooting C is block-banded and large.
  const int n = J.num_cols;
  const int m = n - nphi;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nphi, nphi);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(nphi, m);
  std::vector<Eigen::Triplet<double>> c_entries;
  for (int r = 0; r < J.num_rows; ++r)
    for (int i = J.rows[r]; i < J.rows[r + 1]; ++i) {
      if (J.values[i] == 0.0) continue;  // e.g. the next segment's state in a measurement row
      for (int j = J.rows[r]; j < J.rows[r + 1]; ++j) {
        if (J.values[j] == 0.0) continue;
        const int ci = J.cols[i], cj = J.cols[j];
        const double v = J.values[i] * J.values[j];
        if (ci < nphi && cj < nphi)
          A(ci, cj) += v;
        else if (ci < nphi)
          B(ci, cj - nphi) += v;
        else if (cj >= nphi)
          c_entries.emplace_back(ci - nphi, cj - nphi, v);
      }
    }
  if (m == 0) {
    info.S = A;
  } else {
    Eigen::SparseMatrix<double> C(m, m);
    C.setFromTriplets(c_entries.begin(), c_entries.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(C);
    Eigen::MatrixXd X;
    if (ldlt.info() == Eigen::Success) {
      X = ldlt.solve(Eigen::MatrixXd(B.transpose()));
    }
    if (ldlt.info() != Eigen::Success || !X.allFinite())
      X = Eigen::MatrixXd(C).completeOrthogonalDecomposition().solve(Eigen::MatrixXd(B.transpose()));
    info.S = A - B * X;
  }
  info.S = 0.5 * (info.S + info.S.transpose());
  return info;
}

const char* excitation_hint(int i) {
  static const char* hints[6] = {
      "it needs changes of u (transients of the linear velocity)",
      "it needs changes of w (transients of the angular velocity)",
      "it needs turning (w != 0) while u varies",
      "it needs driving (u != 0) at more than one speed or turn rate",
      "it needs turning while driving (u w != 0)",
      "it needs turning (w != 0)"};
  return hints[i];
}

std::string barely_determined(int p, double half) {
  std::ostringstream why;
  why.precision(3);
  why << "the data barely determine " << kPhiNames[p] << " (95% half-width " << half
      << " exceeds both its estimate and " << kPracticalScale << "): " << excitation_hint(p);
  return why.str();
}

// Finds one parameter the data cannot determine, if any, with the reason: one
// the fit does not depend on, or one of a combination the data cannot see
// (rank deficiency); with `practical`, also the worst barely determined one.
std::optional<std::pair<int, std::string>> find_unidentifiable(const Information& info,
                                                               const Phi& phi, double s2,
                                                               double rank_tolerance,
                                                               bool practical) {
  const int n = static_cast<int>(info.index.size());
  if (n == 0) return std::nullopt;
  const Eigen::VectorXd d = info.S.diagonal();
  const double dmax = std::max(d.maxCoeff(), 0.0);
  // A parameter the fit does not depend on at all.
  for (int i = 0; i < n; ++i)
    if (!(d(i) > 1e-14 * dmax) || dmax == 0.0) {
      const int p = info.index[i];
      return std::make_pair(p, std::string("the fit does not depend on ") + kPhiNames[p] + ": " +
                                   excitation_hint(p));
    }
  // A combination the data cannot see (numerical rank deficiency).
  const Eigen::VectorXd inv_sqrt = d.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd R = inv_sqrt.asDiagonal() * info.S * inv_sqrt.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(R);
  if (eig.eigenvalues()(0) < rank_tolerance * eig.eigenvalues()(n - 1)) {
    const Eigen::VectorXd v = eig.eigenvectors().col(0);
    int worst = 0;
    for (int i = 1; i < n; ++i)
      if (std::abs(v(i)) > std::abs(v(worst))) worst = i;
    std::string partners;
    for (int i = 0; i < n; ++i)
      if (i != worst && std::abs(v(i)) > 0.1)
        partners += std::string(partners.empty() ? "" : ", ") + kPhiNames[info.index[i]];
    const int p = info.index[worst];
    std::string why = std::string("the data determine only a combination of ") + kPhiNames[p] +
                      (partners.empty() ? std::string() : " and " + partners) + ": " +
                      excitation_hint(p);
    return std::make_pair(p, why);
  }
  if (!practical) return std::nullopt;
  // Practically undetermined: a 95% half-width above both |phi| and kPracticalScale.
  const Eigen::MatrixXd cov = info.S.ldlt().solve(Eigen::MatrixXd::Identity(n, n)) * s2;
  int worst = -1;
  double worst_ratio = 1.0;
  for (int i = 0; i < n; ++i) {
    const int p = info.index[i];
    const double half = 1.96 * std::sqrt(std::max(cov(i, i), 0.0));
    const double ratio = half / std::max(std::abs(phi[p]), kPracticalScale);
    if (!std::isfinite(half) || ratio > worst_ratio) {
      worst_ratio = std::isfinite(half) ? ratio : 1e300;
      worst = i;
    }
  }
  if (worst >= 0) {
    const int p = info.index[worst];
    const double half = 1.96 * std::sqrt(std::max(cov(worst, worst), 0.0));
    return std::make_pair(p, barely_determined(p, half));
  }
  return std::nullopt;
}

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
  return q;
}

void check_logs(const std::vector<IdentificationLog>& logs, const char* what) {
  for (const auto& log : logs) {
    const std::size_t n = log.t.size();
    if (log.u_ref.size() != n || log.w_ref.size() != n || log.u.size() != n || log.w.size() != n)
      throw InputError(log.source + ": the log's columns differ in length");
    if (n < kMinLogSamples)
      throw InputError(log.source + ": too few samples for " + what + ": " + std::to_string(n) +
                       ", need at least " + std::to_string(kMinLogSamples));
    for (std::size_t k = 1; k < n; ++k)
      if (!(log.t[k] > log.t[k - 1]))
        throw InputError(log.source + ": sample " + std::to_string(k) + ": t is not increasing");
  }
}

}  // namespace

std::vector<Velocity> simulate_log(const Phi& phi, const IdentificationLog& log, const Velocity& x0,
                                   double max_step_s) {
  std::vector<Velocity> out(log.size());
  Velocity x = x0;
  for (std::size_t k = 0; k < log.size(); ++k) {
    out[k] = x;
    if (k + 1 < log.size()) {
      const double dt = log.t[k + 1] - log.t[k];
      x = rk4_interval<double, double>(phi, x, log.u_ref[k], log.w_ref[k], dt,
                                       substep_count(dt, max_step_s));
    }
  }
  return out;
}

IdentificationReport identify(const std::vector<IdentificationLog>& logs,
                              const std::vector<IdentificationLog>& validation,
                              const IdentificationOptions& options) {
  options.validate();
  if (logs.empty()) throw InputError("identify: no log to fit");
  check_logs(logs, "identification");
  check_logs(validation, "validation");

  IdentificationReport report;
  report.method = options.method;
  report.loss = options.loss;
  Identifier id(logs, options);
  report.loss_scale = id.loss_scale();
  for (int i = 0; i < 6; ++i) report.fixed[i] = options.fixed[i].has_value();
  for (const auto& log : logs) report.samples += log.size();

  id.equation_error();
  id.sanitize_start();
  report.equation_error_phi = id.phi();

  // Holds the parameters the current problem cannot determine at their start
  // values, one at a time, refitting after each; returns the last information.
  std::array<bool, 6> constant{};
  double s2 = 1.0;
  std::array<bool, 6> held_practical{};
  auto screen = [&](std::unique_ptr<ceres::Problem>& problem, const auto& rebuild,
                    const std::string& stage, bool dense, bool practical) {
    Information info;
    for (int round = 0; round <= 6; ++round) {
      for (int i = 0; i < 6; ++i) constant[i] = report.fixed[i] || id.held()[i];
      info = information(*problem, id.phi_data(), constant);
      const int dof = info.residuals - info.parameters;
      s2 = dof > 0 ? 2.0 * info.cost / dof : 1.0;
      const auto bad = find_unidentifiable(info, id.phi(), s2, options.rank_tolerance, practical);
      if (!bad) break;
      id.held()[bad->first] = true;
      held_practical[bad->first] = bad->second.rfind("the data barely", 0) == 0;
      id.phi_data()[bad->first] = options.initial_guess[bad->first];
      report.reasons.emplace_back(kPhiNames[bad->first], bad->second);
      problem = rebuild();
      id.solve(*problem, stage, dense);
    }
    return info;
  };

  if (options.method == Method::kOutputError) {
    // Multiple shooting, screened: a parameter the data do not determine would
    // otherwise wander (e.g. phi2 -> 0 with no turning) and make the single-
    // shooting simulation stiff or divergent.
    auto rebuild = [&]() { return id.multiple_shooting_problem(); };
    std::unique_ptr<ceres::Problem> ms = rebuild();
    id.solve(*ms, "multiple shooting", /*dense=*/false);
    // Cheap test first: a converged fit with stable, plausible time constants
    // needs no screening here (single shooting screens again anyway).
    if (!id.plausible()) screen(ms, rebuild, "multiple shooting", false, /*practical=*/true);
    id.finish_multiple_shooting();
    // Barely determined parameters were held only to keep multiple shooting
    // from wandering; single shooting estimates them again, so that the
    // intervals of their correlated partners stay honest (marginal, not
    // conditional on a guess). They are flagged again below if still weak.
    for (int i = 0; i < 6; ++i)
      if (held_practical[i]) {
        id.held()[i] = false;
        held_practical[i] = false;
        std::erase_if(report.reasons, [&](const auto& r) { return r.first == kPhiNames[i]; });
      }
  }
  id.size_substeps();  // for the final problem (and the equation-error fit quality)

  auto build = [&]() {
    return options.method == Method::kOutputError ? id.output_error_problem()
                                                  : id.equation_error_problem();
  };
  std::unique_ptr<ceres::Problem> problem = build();
  if (options.method == Method::kOutputError)
    id.solve(*problem, "single shooting", /*dense=*/true);
  if (options.method == Method::kEquationError && id.equation_error_rows() == 0)
    throw InputError("identify: no sample has neighbours within the derivative window (" +
                     std::to_string(options.derivative.half_window_s) +
                     " s): the equation-error method needs denser logs");
  const Information info = screen(problem, build,
                                  options.method == Method::kOutputError ? "single shooting"
                                                                         : "equation error",
                                  true, /*practical=*/false);
  report.phi = id.phi();
  report.residual_variance = s2;

  // Covariance of the free, identifiable parameters from Ceres.
  std::vector<int> free;
  for (int i = 0; i < 6; ++i)
    if (!constant[i]) free.push_back(i);
  if (!free.empty()) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.num_threads = 1;
    co.apply_loss_function = true;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> pairs;
    for (std::size_t a = 0; a < free.size(); ++a)
      for (std::size_t b = a; b < free.size(); ++b)
        pairs.emplace_back(&id.phi_data()[free[a]], &id.phi_data()[free[b]]);
    Eigen::MatrixXd cov(free.size(), free.size());
    if (covariance.Compute(pairs, problem.get())) {
      for (std::size_t a = 0; a < free.size(); ++a)
        for (std::size_t b = a; b < free.size(); ++b) {
          double v = 0.0;
          covariance.GetCovarianceBlock(&id.phi_data()[free[a]], &id.phi_data()[free[b]], &v);
          cov(a, b) = cov(b, a) = v * s2;
        }
    } else {
      // Ceres refuses a nearly singular Jacobian; the Schur complement still has
      // an inverse there (find_unidentifiable left it full rank).
      cov = info.S.completeOrthogonalDecomposition().pseudoInverse() * s2;
    }
    for (std::size_t a = 0; a < free.size(); ++a)
      for (std::size_t b = 0; b < free.size(); ++b) report.covariance(free[a], free[b]) = cov(a, b);
  }
  for (int i = 0; i < 6; ++i) {
    if (report.fixed[i]) {
      report.std_error[i] = 0.0;
      report.ci95[i] = std::make_pair(report.phi[i], report.phi[i]);
      continue;
    }
    if (id.held()[i]) continue;
    const double se = std::sqrt(std::max(report.covariance(i, i), 0.0));
    report.std_error[i] = se;
    report.ci95[i] = std::make_pair(report.phi[i] - 1.96 * se, report.phi[i] + 1.96 * se);
  }
  // Barely determined: estimated, with its (wide) interval, but flagged.
  for (int i = 0; i < 6; ++i) {
    if (constant[i] || !report.std_error[i]) continue;
    const double half = 1.96 * *report.std_error[i];
    if (half > std::max(std::abs(report.phi[i]), kPracticalScale))
      report.reasons.emplace_back(kPhiNames[i], barely_determined(i, half));
  }
  for (int i = 0; i < 6; ++i)
    if (id.held()[i] || std::any_of(report.reasons.begin(), report.reasons.end(),
                                    [&](const auto& r) { return r.first == kPhiNames[i]; }))
      report.unidentifiable.push_back(kPhiNames[i]);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      if (constant[i] || constant[j]) continue;
      const double den = std::sqrt(report.covariance(i, i) * report.covariance(j, j));
      if (den > 0.0 && std::isfinite(den))
        report.correlation[i][j] = i == j ? 1.0 : std::clamp(report.covariance(i, j) / den, -1.0, 1.0);
    }

  // Fit quality by simulation on the fitting logs (initial states fitted) and on
  // the validation logs (their initial states fitted with phi held).
  if (options.method == Method::kEquationError) {
    auto& x0 = id.initial_states();
    x0.clear();
    for (const auto& p : id.prepared()) x0.push_back({p.u_s.value[0], p.w_s.value[0]});
    auto p = id.single_shooting_problem(x0, id.prepared(), true);
    id.solve(*p, "initial states", true);
  }
  report.noise_u = id.noise_u();
  report.noise_w = id.noise_w();
  report.fit = fit_quality(id, report.phi, id.prepared(), id.initial_states());
  if (!validation.empty()) {
    std::vector<PreparedLog> vp;
    std::vector<std::array<double, 2>> x0;
    for (const auto& log : validation) {
      PreparedLog p;
      p.log = &log;
      p.dt.resize(log.size() - 1);
      p.substeps.resize(log.size() - 1);
      for (std::size_t k = 0; k + 1 < log.size(); ++k) {
        p.dt[k] = log.t[k + 1] - log.t[k];
        p.substeps[k] = substep_count(p.dt[k], options.max_step_s);
      }
      x0.push_back({log.u[0], log.w[0]});
      vp.push_back(std::move(p));
    }
    auto p = id.single_shooting_problem(x0, vp, true);
    const bool was_interrupted = id.interrupted();
    if (!was_interrupted) id.solve(*p, "validation initial states", true);
    report.validation = fit_quality(id, report.phi, vp, x0);
  }
  report.stages = id.stages();
  report.interrupted = id.interrupted();
  return report;
}

}  // namespace formtune::identification
