// What changes during a run, and when (docs/model.md §5.3): the plant's
// parameters switch once, at the disturbance time, from phi to factor ⊙ phi;
// the controller's model of them, phi_model, never does. One schedule for
// the simulator's two modes, SampledPlant and both gradient passes
// (sensitivity.cpp), so that all of them switch at the same time to the same
// parameters. Internal to formtune_simulation.
#pragma once

#include <optional>

#include "formtune/simulation/scenario.hpp"

namespace formtune::detail {

struct DisturbanceSchedule {
  explicit DisturbanceSchedule(const Scenario& s)
      : plant_phi_before(s.robot.phi),
        plant_phi_after(s.robot.phi),
        controller_phi(s.robot.phi_model) {
    if (!s.disturbance) return;
    plant_phi_after = s.disturbance->factor.cwiseProduct(s.robot.phi);
    const double td = s.disturbance->time_s;
    // Disturbed from the start: no switch. At or after the end it could have
    // no effect (Scenario::validate refuses it): no switch either.
    if (td <= 0.0)
      plant_phi_before = plant_phi_after;
    else if (td < s.simulation.duration_s)
      switch_time = td;
  }

  /// The disturbance time if inside (0, duration): the one switch while running.
  std::optional<double> switch_time;
  /// The plant's parameters from t = 0 (already disturbed if the disturbance
  /// time is <= 0), and from switch_time on.
  Phi plant_phi_before;
  Phi plant_phi_after;
  /// The compensators' model (robot.phi_model, CascadeConfig::phi_model): the
  /// same before and after the switch, so a disturbance is a model error.
  Phi controller_phi;
};

}  // namespace formtune::detail
