// The cost of the control step, the formation model, the closed-loop
// right-hand sides and one closed-loop episode per cascade. Fixtures own preallocated state;
// nothing is allocated in the timed loops of the control step.
#include <benchmark/benchmark.h>

#include "formtune/controllers/sampled_controller.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/simulation/simulator.hpp"

namespace {

using namespace formtune;

/// The full cascade control step for three robots: outer law with its AD
/// derivative, inner law — what the continuous-mode right-hand side calls.
void BM_ControlStepContinuous(benchmark::State& state, const char* cascade) {
  const Scenario s = load_scenario("paper-exp1", std::string(cascade));
  const CascadeController controller(cascade_config(s));
  FormationState x;
  for (int i = 0; i < 3; ++i) {
    x.h(2 * i) = s.initial[i](0);
    x.h(2 * i + 1) = s.initial[i](1);
    x.psi(i) = s.initial[i](2);
  }
  x.U << 0.1, 0.02, 0.12, -0.01, 0.09, 0.03;
  const Vec6 z_F = Vec6::Constant(0.01), z_V = Vec6::Constant(0.02);
  const ReferenceSample ref = evaluate_reference(s.reference, 3.0);
  ControlOutput out;
  for (auto _ : state) {
    step_continuous(controller, x, z_F, z_V, ref, out);
    benchmark::DoNotOptimize(out.U_ref.data());
    benchmark::ClobberMemory();
  }
}

/// The sampled-mode control step at t_k: outer law in double, inner law.
void BM_ControlStepSampled(benchmark::State& state, const char* cascade) {
  const Scenario s = load_scenario("paper-exp1", std::string(cascade));
  const CascadeController controller(cascade_config(s));
  FormationState x;
  for (int i = 0; i < 3; ++i) {
    x.h(2 * i) = s.initial[i](0);
    x.h(2 * i + 1) = s.initial[i](1);
    x.psi(i) = s.initial[i](2);
  }
  x.U << 0.1, 0.02, 0.12, -0.01, 0.09, 0.03;
  const Vec6 z_F = Vec6::Constant(0.01), z_V = Vec6::Constant(0.02);
  const ReferenceSample ref = evaluate_reference(s.reference, 3.0);
  ControlOutput out;
  out.Udot_c = Vec6::Constant(0.01);
  for (auto _ : state) {
    controller.outer_double(x, z_F, ref, out);
    out.U_ref = controller.inner(out.U_c, out.Udot_c, x.U, z_V);
    benchmark::DoNotOptimize(out.U_ref.data());
    benchmark::ClobberMemory();
  }
}

/// The same sampled-mode step through the robot-side object (SampledController:
/// formation error, z_F, outer law, Udot_c, z_V, inner law, checks) on a
/// moving formation, so that every call is a fresh sample.
void BM_ControlStepSampledController(benchmark::State& state, const char* cascade) {
  const Scenario s = load_scenario("paper-exp1", std::string(cascade));
  SampledController controller(cascade_config(s), 0.1);
  std::vector<RobotState> robots = s.initial;
  for (int i = 0; i < 3; ++i) robots[i].tail<2>() << 0.1, 0.02;
  const ReferenceSample ref = evaluate_reference(s.reference, 3.0);
  long k = 0;
  for (auto _ : state) {
    robots[0](0) = s.initial[0](0) + 1e-4 * static_cast<double>(k++ % 64);
    const ControlOutput& out = controller.step(0.1 * static_cast<double>(k), robots, ref);
    benchmark::DoNotOptimize(out.U_ref.data());
    benchmark::ClobberMemory();
  }
  if (!controller.ok()) state.SkipWithError(controller.failure_reason().c_str());
}

/// The reference as a waypoint path of `rows` rows sampled from the scenario's
/// own (the paper's circle) over [0, 50] s: the same numbers to ~1e-11, so
/// the two benchmarks below differ only in how q_d(t) is evaluated.
ReferenceSpec circle_as_waypoints(const ReferenceSpec& circle, int rows) {
  std::vector<double> t;
  for (int i = 0; i < rows; ++i) t.push_back(50.0 * i / (rows - 1));
  return sampled_as_waypoints(circle, t);
}

/// A sampled control step with its reference: evaluate_reference(t_k) (the
/// circle's closed form, or the quintic spline of a 10,000-row waypoint path:
/// a binary search over the knots and de Boor's recurrence, docs/model.md
/// §3.7) and SampledController::step, with t_k walking through the run so
/// that every call locates a different segment.
void BM_ControlStepWithReference(benchmark::State& state, int waypoint_rows) {
  const Scenario s = load_scenario("paper-exp1", std::string("pd-smcv"));
  const ReferenceSpec reference =
      waypoint_rows > 0 ? circle_as_waypoints(s.reference, waypoint_rows) : s.reference;
  SampledController controller(cascade_config(s), 0.1);
  std::vector<RobotState> robots = s.initial;
  for (int i = 0; i < 3; ++i) robots[i].tail<2>() << 0.1, 0.02;
  long k = 0;
  for (auto _ : state) {
    // 0.1 s samples through 0..50 s, jumping by 37 samples so that
    // consecutive calls are in different segments (no cache-friendly walk).
    const double t_k = 0.1 * static_cast<double>((37 * k++) % 500);
    robots[0](0) = s.initial[0](0) + 1e-4 * static_cast<double>(k % 64);
    const ControlOutput& out = controller.step(t_k, robots, evaluate_reference(reference, t_k));
    benchmark::DoNotOptimize(out.U_ref.data());
    benchmark::ClobberMemory();
  }
  if (!controller.ok()) state.SkipWithError(controller.failure_reason().c_str());
}

/// The formation model of docs/model.md §2 in double: q = f(h), h = f^-1(q), J = dq/dh.
Vec6 bench_h() { return (Vec6() << 10.5, 1.5, 9.5, 0.0, 11.5, -0.5).finished(); }
void BM_FormationForward(benchmark::State& state) {
  Vec6 h = bench_h();
  for (auto _ : state) {
    benchmark::DoNotOptimize(h.data());
    const Vec6 q = formation_q<double>(h);
    benchmark::DoNotOptimize(q.data());
  }
}
void BM_FormationInverse(benchmark::State& state) {
  Vec6 q = formation_q<double>(bench_h());
  for (auto _ : state) {
    benchmark::DoNotOptimize(q.data());
    const Vec6 h = formation_inverse<double>(q);
    benchmark::DoNotOptimize(h.data());
  }
}
void BM_FormationJacobian(benchmark::State& state) {
  Vec6 h = bench_h();
  for (auto _ : state) {
    benchmark::DoNotOptimize(h.data());
    const Mat6 J = formation_jacobian<double>(h);
    benchmark::DoNotOptimize(J.data());
  }
}

/// The closed-loop right-hand sides the integrators call (paper-exp1 state).
struct RhsFixture {
  explicit RhsFixture(const char* cascade)
      : scenario(load_scenario("paper-exp1", std::string(cascade))), loop(scenario) {
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 5; ++k) y[5 * i + k] = scenario.initial[i](k);
    y[3] = 0.1;
    y[4] = 0.02;
    plant_rhs.held_U_ref_ << 0.2, 0.1, 0.3, -0.1, 0.1, 0.0;
  }
  Scenario scenario;
  detail::ClosedLoop loop;
  detail::SampledPlantRhs plant_rhs{scenario.reference, scenario.robot.a_m, scenario.robot.phi};
  double y[detail::kSampledStates] = {};
  double ydot[detail::kSampledStates] = {};
};
/// Continuous mode: the whole cascade's ODE (27 states: control step + plant).
void BM_ClosedLoopRhsContinuous(benchmark::State& state, const char* cascade) {
  RhsFixture f(cascade);
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.loop.continuous_rhs(3.0, f.y, f.ydot));
    benchmark::ClobberMemory();
  }
}
/// Continuous mode: the 19 metric integrands (another control step).
void BM_ClosedLoopQuadratures(benchmark::State& state) {
  RhsFixture f("pd-smcv");
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.loop.quadrature_rhs(3.0, f.y, f.ydot));
    benchmark::ClobberMemory();
  }
}
/// Sampled mode between samples: plant under the held command + metric integrands (34).
void BM_ClosedLoopRhsSampled(benchmark::State& state) {
  RhsFixture f("pd-smcv");
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.plant_rhs(3.0, f.y, f.ydot));
    benchmark::ClobberMemory();
  }
}

void BM_Episode(benchmark::State& state, const char* preset, const char* cascade, double Ts) {
  Scenario s = load_scenario(preset, std::string(cascade));
  if (Ts > 0) s.simulation.sample_time_s = Ts;
  long steps = 0;
  for (auto _ : state) {
    const SimulationResult r = simulate(s);
    if (!r.ok()) state.SkipWithError(r.message.c_str());
    steps = r.steps;
    benchmark::DoNotOptimize(r.metrics.ise.data());
  }
  state.counters["steps"] = static_cast<double>(steps);
}

/// paper-exp1 (pd-smcv) on its circle, or on the circle as a waypoint path
/// of `waypoint_rows` rows: the whole episode, where the reference is
/// evaluated at every right-hand side (continuous) or sample (sampled).
void BM_EpisodeOnWaypoints(benchmark::State& state, int waypoint_rows, double Ts) {
  Scenario s = load_scenario("paper-exp1", std::string("pd-smcv"));
  if (Ts > 0) s.simulation.sample_time_s = Ts;
  if (waypoint_rows > 0) s.reference = circle_as_waypoints(s.reference, waypoint_rows);
  for (auto _ : state) {
    const SimulationResult r = simulate(s);
    if (!r.ok()) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.metrics.ise.data());
  }
}

}  // namespace

BENCHMARK_CAPTURE(BM_EpisodeOnWaypoints, circle_continuous, 0, 0.0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EpisodeOnWaypoints, waypoints_10000_continuous, 10000, 0.0)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EpisodeOnWaypoints, circle_sampled_0_1, 0, 0.1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EpisodeOnWaypoints, waypoints_10000_sampled_0_1, 10000, 0.1)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(BM_ControlStepContinuous, pd, "pd");
BENCHMARK_CAPTURE(BM_ControlStepContinuous, pd_di, "pd-di");
BENCHMARK_CAPTURE(BM_ControlStepContinuous, pd_smcv, "pd-smcv");
BENCHMARK_CAPTURE(BM_ControlStepContinuous, smc, "smc");
BENCHMARK_CAPTURE(BM_ControlStepContinuous, smc_smcv, "smc-smcv");
BENCHMARK_CAPTURE(BM_ControlStepContinuous, smc_di, "smc-di");

BENCHMARK_CAPTURE(BM_ControlStepSampled, pd, "pd");
BENCHMARK_CAPTURE(BM_ControlStepSampled, pd_smcv, "pd-smcv");
BENCHMARK_CAPTURE(BM_ControlStepSampled, smc_di, "smc-di");

BENCHMARK_CAPTURE(BM_ControlStepSampledController, pd, "pd");
BENCHMARK_CAPTURE(BM_ControlStepSampledController, pd_smcv, "pd-smcv");
BENCHMARK_CAPTURE(BM_ControlStepSampledController, smc_di, "smc-di");

BENCHMARK_CAPTURE(BM_ControlStepWithReference, circle, 0);
BENCHMARK_CAPTURE(BM_ControlStepWithReference, waypoints_10000, 10000);

BENCHMARK(BM_FormationForward);
BENCHMARK(BM_FormationInverse);
BENCHMARK(BM_FormationJacobian);

BENCHMARK_CAPTURE(BM_ClosedLoopRhsContinuous, pd, "pd");
BENCHMARK_CAPTURE(BM_ClosedLoopRhsContinuous, pd_smcv, "pd-smcv");
BENCHMARK_CAPTURE(BM_ClosedLoopRhsContinuous, smc_di, "smc-di");
BENCHMARK(BM_ClosedLoopQuadratures);
BENCHMARK(BM_ClosedLoopRhsSampled);

// One episode of each cascade on both presets, continuous (default
// tolerances) and sampled at Ts = 0.1; exp1/pd_smcv is the headline
// (reports/benchmarks/README.md).
// The names are stringized macro arguments ("exp1/pd/continuous"): the
// formatter would space the slashes into them.
// clang-format off
#define FORMTUNE_EPISODES(NAME, CASCADE)                                              \
  BENCHMARK_CAPTURE(BM_Episode, exp1/NAME/continuous, "paper-exp1", CASCADE, 0.0)     \
      ->Unit(benchmark::kMillisecond);                                                \
  BENCHMARK_CAPTURE(BM_Episode, exp1/NAME/sampled_0.1, "paper-exp1", CASCADE, 0.1)    \
      ->Unit(benchmark::kMillisecond);                                                \
  BENCHMARK_CAPTURE(BM_Episode, exp2/NAME/continuous, "paper-exp2", CASCADE, 0.0)     \
      ->Unit(benchmark::kMillisecond);                                                \
  BENCHMARK_CAPTURE(BM_Episode, exp2/NAME/sampled_0.1, "paper-exp2", CASCADE, 0.1)    \
      ->Unit(benchmark::kMillisecond)
FORMTUNE_EPISODES(pd, "pd");
FORMTUNE_EPISODES(pd_di, "pd-di");
FORMTUNE_EPISODES(pd_smcv, "pd-smcv");
FORMTUNE_EPISODES(smc, "smc");
FORMTUNE_EPISODES(smc_smcv, "smc-smcv");
FORMTUNE_EPISODES(smc_di, "smc-di");
// clang-format on
