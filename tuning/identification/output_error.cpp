// The output-error problems (identification.hpp): the velocity dynamics of
// docs/model.md §1.2 simulated under the held commands and fitted to the
// measured velocities, by multiple shooting (stage 1) and single shooting
// (stage 2, the exact maximum-likelihood cost under white noise).
#include <algorithm>
#include <cmath>
#include <limits>

#include "formtune/tuning/identification/identifier.hpp"
#include "formtune/tuning/identification/segment_cost.hpp"

namespace formtune::identification::detail {

void Identifier::size_substeps() {
  double h = options_.max_step_s;
  const double tau_u = phi_[3] != 0.0 ? std::abs(phi_[0] / phi_[3]) : 0.0;
  const double tau_w = phi_[5] != 0.0 ? std::abs(phi_[1] / phi_[5]) : 0.0;
  for (double tau : {tau_u, tau_w})
    if (tau > 0.0) h = std::min(h, tau / 10.0);
  h = std::max(h, 1e-4);
  for (auto& p : prepared_) p.size_substeps(h);
}

std::unique_ptr<ceres::Problem> Identifier::multiple_shooting_problem() {
  size_substeps();
  const Weights wt{1.0 / noise_u_, 1.0 / noise_w_};
  auto problem_ptr = std::make_unique<ceres::Problem>(problem_options());
  ceres::Problem& problem = *problem_ptr;
  add_phi_blocks(problem);
  if (delay_model_) add_delay_block(problem);
  struct Seg {
    const PreparedLog* p;
    std::size_t a, b;
    double* s;
  };
  std::vector<Seg> segs;
  const bool fresh = segment_states_.empty();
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
    }
  }
  for (std::size_t i = 0; i < segs.size(); ++i) segs[i].s = segment_states_[i].data();
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Seg& g = segs[i];
    const bool last = i + 1 == segs.size() || segs[i + 1].p != g.p;
    std::vector<double*> blocks = phi_ptrs();
    blocks.push_back(g.s);
    if (delay_model_) {
      if (!last) blocks.push_back(segs[i + 1].s);
      blocks.push_back(&delay_);
      if (!last) {
        auto* f = new DelayedShootingSegment{
            g.p, g.a, g.b, wt, options_.loss, scale_, options_.continuity_weight};
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<DelayedShootingSegment, ceres::DYNAMIC, 1, 1, 1, 1, 1,
                                            1, 2, 2, 1>(f, f->residuals()),
            nullptr, blocks);
      } else {
        auto* f = new DelayedFinalSegment{g.p, g.a, g.b, wt, options_.loss, scale_};
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<DelayedFinalSegment, ceres::DYNAMIC, 1, 1, 1, 1, 1, 1,
                                            2, 1>(f, f->residuals()),
            nullptr, blocks);
      }
    } else {
      if (!last) blocks.push_back(segs[i + 1].s);
      problem.AddResidualBlock(new SegmentCost(*g.p, g.a, g.b, wt, options_.loss, scale_,
                                               last ? 0.0 : options_.continuity_weight),
                               nullptr, blocks);
    }
  }
  first_segment_.clear();
  for (std::size_t i = 0; i < segs.size(); ++i)
    if (i == 0 || segs[i - 1].p != segs[i].p) first_segment_.push_back(i);
  return problem_ptr;
}

void Identifier::finish_multiple_shooting() {
  initial_states_.clear();
  for (std::size_t i : first_segment_) initial_states_.push_back(segment_states_[i]);
  reestimate_noise();
  size_substeps();
}

void Identifier::reestimate_noise() {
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

std::unique_ptr<ceres::Problem> Identifier::single_shooting_problem(
    std::vector<std::array<double, 2>>& x0, const std::vector<PreparedLog>& logs,
    bool phi_constant) {
  auto problem = std::make_unique<ceres::Problem>(problem_options());
  add_phi_blocks(*problem);
  if (delay_model_) add_delay_block(*problem, phi_constant);
  const Weights wt{1.0 / noise_u_, 1.0 / noise_w_};
  for (std::size_t e = 0; e < logs.size(); ++e) {
    std::vector<double*> blocks = phi_ptrs();
    blocks.push_back(x0[e].data());
    if (delay_model_) {
      blocks.push_back(&delay_);
      auto* f =
          new DelayedFinalSegment{&logs[e], 0, logs[e].log->size() - 1, wt, options_.loss, scale_};
      problem->AddResidualBlock(
          new ceres::AutoDiffCostFunction<DelayedFinalSegment, ceres::DYNAMIC, 1, 1, 1, 1, 1, 1, 2,
                                          1>(f, f->residuals()),
          nullptr, blocks);
      continue;
    }
    problem->AddResidualBlock(
        new SegmentCost(logs[e], 0, logs[e].log->size() - 1, wt, options_.loss, scale_, 0.0),
        nullptr, blocks);
  }
  if (phi_constant)
    for (double* p : phi_ptrs()) problem->SetParameterBlockConstant(p);
  return problem;
}

std::unique_ptr<ceres::Problem> Identifier::output_error_problem() {
  if (initial_states_.size() != prepared_.size()) {
    initial_states_.clear();
    for (const auto& p : prepared_) initial_states_.push_back({p.u_s.value[0], p.w_s.value[0]});
  }
  return single_shooting_problem(initial_states_, prepared_, false);
}

void Identifier::profile_delay() {
  double step = options_.max_delay_s;
  for (const auto& p : prepared_) {
    std::vector<double> dt = p.dt;
    std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
    step = std::min(step, dt[dt.size() / 2]);
  }
  step = std::max(step, options_.max_delay_s / 1000.0);
  const int points = static_cast<int>(std::floor(options_.max_delay_s / step + 1e-9));
  const Weights wt{1.0 / noise_u_, 1.0 / noise_w_};
  for (int round = 0; round < 2 && !stopped(); ++round) {
    size_substeps();
    const Phi phi = this->phi();
    double best = 0.0, best_cost = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= points; ++i) {
      delay_ = i * step;
      double cost = 0.0;
      for (const auto& p : prepared_) {
        const auto sim = simulate(phi, p, {p.u_s.value[0], p.w_s.value[0]});
        for (std::size_t k = 0; k < sim.size(); ++k) {
          const double ru = (sim[k](0) - p.log->u[k]) * wt.u, rw = (sim[k](1) - p.log->w[k]) * wt.w;
          cost += robustify(ru, options_.loss, scale_) * robustify(ru, options_.loss, scale_) +
                  robustify(rw, options_.loss, scale_) * robustify(rw, options_.loss, scale_);
        }
      }
      if (std::isfinite(cost) && cost < best_cost) {
        best_cost = cost;
        best = delay_;
      }
    }
    delay_ = best;
    // phi for that dead time (the equation error sees the delayed commands).
    equation_error();
    sanitize_start();
  }
}

}  // namespace formtune::identification::detail
