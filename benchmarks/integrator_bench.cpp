// Why the sampled mode keeps its own Dormand–Prince 5(4)
// (src/simulation/detail/dormand_prince.hpp): the same sampled episodes with Boost.Odeint's
// runge_kutta_dopri5 (Debian's libboost-dev, header-only) as the plant integrator,
// beside `simulate` (BM_Episode in core_bench.cpp runs the same scenarios).
//
// Both variants run the same loop — SampledController::step at t_k, the plant and
// the 19 metric integrals (SampledPlantRhs) integrated to t_k+1 under the held
// command, restarted at every sample — at the scenario's rtol/atol. Odeint's
// controlled stepper is set to the same weights, err / (atol + rtol |y|), in its
// max norm (ours: the RMS norm over the 34 states); the counters report the
// steps each took and how far apart their ISE sums are.
#include <benchmark/benchmark.h>

#include <array>
#include <boost/numeric/odeint.hpp>
#include <string>

#include "formtune/controllers/sampled_controller.hpp"
#include "formtune/simulation/detail/closed_loop.hpp"
#include "formtune/formats/scenario_yaml.hpp"
#include "formtune/simulation/simulator.hpp"

namespace formtune {
namespace {

using State = std::array<double, detail::kSampledStates>;

/// One sampled episode with Odeint between samples. Returns the ISE sum;
/// `steps` gets the accepted steps.
double odeint_episode(const Scenario& s, long& steps) {
  namespace odeint = boost::numeric::odeint;
  const double Ts = *s.simulation.sample_time_s, T = s.simulation.duration_s;
  const long N = std::lround(T / Ts);
  SampledController controller(cascade_config(s), Ts);
  detail::SampledPlantRhs rhs(s.reference, s.robot.a_m, s.robot.phi);
  State y{};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 5; ++k) y[5 * i + k] = s.initial[i](k);
  auto system = [&rhs](const State& x, State& dxdt, double t) { rhs(t, x.data(), dxdt.data()); };
  // The error weights closest to ours: atol + rtol |y| (a_x = 1, a_dxdt = 0),
  // in Odeint's max norm (ours is the RMS norm, a looser test for 34 states).
  using Dopri5 = odeint::runge_kutta_dopri5<State>;
  using Checker =
      odeint::default_error_checker<double, Dopri5::algebra_type, Dopri5::operations_type>;
  odeint::controlled_runge_kutta<Dopri5> stepper(
      Checker(s.simulation.atol, s.simulation.rtol, 1.0, 0.0));
  steps = 0;
  double dt = 1e-3;
  for (long k = 0; k < N; ++k) {
    const double t_k = k * Ts, t_next = (k + 1 == N) ? T : (k + 1) * Ts;
    std::array<RobotState, 3> robots;
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 5; ++c) robots[i](c) = y[5 * i + c];
    const ControlOutput& out = controller.step(t_k, robots, evaluate_reference(s.reference, t_k));
    if (!controller.ok()) return -1.0;
    rhs.held_U_ref_ = out.U_ref;
    // A fresh stepper state per sample: the command jumped (FSAL must not carry over).
    stepper.reset();
    steps += static_cast<long>(
        odeint::integrate_adaptive(stepper, system, y, t_k, t_next, std::min(dt, t_next - t_k)));
  }
  double ise_sum = 0.0;
  for (int j = 0; j < 6; ++j) ise_sum += y[detail::kRobotStates + j];
  return ise_sum;
}

void BM_SampledEpisodeOdeintDopri5(benchmark::State& state, const char* preset,
                                   const char* cascade) {
  Scenario s = load_scenario(preset, std::string(cascade));
  s.simulation.sample_time_s = 0.1;
  long steps = 0;
  double ise_sum = 0.0;
  for (auto _ : state) {
    ise_sum = odeint_episode(s, steps);
    benchmark::DoNotOptimize(ise_sum);
  }
  const SimulationResult ours = simulate(s);
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["ours_steps"] = static_cast<double>(ours.steps);
  state.counters["ise_rel_diff"] =
      std::abs(ise_sum - ours.metrics.ise.sum()) / ours.metrics.ise.sum();
}

}  // namespace

// The names are stringized macro arguments ("exp1/pd/continuous"): the
// formatter would space the slashes into them.
// clang-format off
BENCHMARK_CAPTURE(BM_SampledEpisodeOdeintDopri5, exp1/pd/sampled_0.1, "paper-exp1", "pd")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SampledEpisodeOdeintDopri5, exp1/pd_smcv/sampled_0.1, "paper-exp1", "pd-smcv")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SampledEpisodeOdeintDopri5, exp1/smc_di/sampled_0.1, "paper-exp1", "smc-di")
    ->Unit(benchmark::kMillisecond);
// clang-format on

}  // namespace formtune
