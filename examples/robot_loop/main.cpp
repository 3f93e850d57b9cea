// robot_loop SCENARIO.yaml: the library's sampled controller against the
// library's steppable plant, one sample at a time, as a robot's control loop
// would run it (docs/embedding.md). Prints
//   {"ise": {"d1": …, "d2": …, "beta": …, "xc": …, "yc": …, "theta": …}, "effort": …}
// which equals `formtune simulate SCENARIO.yaml --json` (same code, same order).
// Exit status: 0 done, 1 the run failed (when and why on stderr), 2 bad input.
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "formtune/controllers/sampled_controller.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/models/reference.hpp"
#include "formtune/simulation/sampled_plant.hpp"
#include "formtune/formats/scenario_yaml.hpp"

int main(int argc, char** argv) {
  using namespace formtune;
  if (argc != 2) {
    std::cerr << "usage: robot_loop SCENARIO.yaml (a sampled-mode scenario)\n";
    return 2;
  }
  try {
    const Scenario scenario = load_scenario(argv[1]);
    if (!scenario.simulation.sample_time_s) {
      std::cerr << "robot_loop: " << argv[1]
                << ": simulation.sample_time: expected a number > 0 (a sampled-mode scenario), "
                   "got nothing\n";
      return 2;
    }
    const double Ts = *scenario.simulation.sample_time_s;
    const double T = scenario.simulation.duration_s;
    const long N = std::lround(T / Ts);  // duration is a whole number of samples (validated)

    SampledController controller(cascade_config(scenario), Ts);  // the robot side
    SampledPlant plant(scenario);                                // the robots, simulated
    std::vector<RobotState> measured(3);  // the three robots' states, filled each sample
    for (long k = 0; k < N; ++k) {
      const double t_k = k * Ts;
      // Measure, compute, send: the robots' states at t_k and the reference there.
      plant.read_robots(measured);
      const ReferenceSample reference = evaluate_reference(scenario.reference, t_k);
      const ControlOutput& command = controller.step(t_k, measured, reference);
      if (!controller.ok()) {
        // A robot would stop here (command is zero) and wait for a reset().
        std::cerr << "robot_loop: run failed: t = " << t_k << " s: " << controller.failure_reason()
                  << "\n";
        return 1;
      }
      // Hold the command until the next sample.
      const double t_next = k == N - 1 ? T : (k + 1) * Ts;
      if (plant.advance(command.U_ref, t_next) != SimulationStatus::kOk) {
        std::cerr << "robot_loop: run failed: " << plant.message() << "\n";
        return 1;
      }
    }

    const Metrics metrics = plant.metrics();
    nlohmann::ordered_json ise;
    for (int j = 0; j < 6; ++j) ise[kFormationNames[j]] = metrics.ise(j);
    const nlohmann::ordered_json out = {{"ise", ise}, {"effort", metrics.effort}};
    std::cout << out.dump(2) << "\n";
    return 0;
  } catch (const InputError& e) {
    std::cerr << "robot_loop: " << e.what() << "\n";
    return 2;
  }
}
