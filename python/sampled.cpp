// formtune.SampledController and formtune.SampledPlant: the sampled mode's
// discrete cascade (docs/model.md §5.2) and the simulated robots as a plant
// stepped one sample at a time, for hardware-in-the-loop scripts. A Python
// loop of step() and advance() is exactly what `simulate` runs in sampled
// mode (the same two C++ classes), so it reproduces its result.
#include "arrays.hpp"
#include "bindings.hpp"
#include "convert.hpp"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <optional>

#include "formtune/controllers/sampled_controller.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/simulation/sampled_plant.hpp"

namespace py = pybind11;

namespace formtune::python {
namespace {

using RowMajorStates = Eigen::Matrix<double, 3, 5, Eigen::RowMajor>;

/// A (3, 5) array of [x y psi u w] per robot, finite.
std::array<RobotState, 3> robots_argument(const py::handle& value, const char* where) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 5)
    throw InputError(
        std::string(where) +
        ": robots: expected an array of shape (3, 5) (x, y, psi, u, w of robots 1, 2, 3)");
  std::array<RobotState, 3> robots;
  auto r = a.unchecked<2>();
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 5; ++k) robots[static_cast<std::size_t>(i)](k) = r(i, k);
  return robots;
}

Vec6 six_argument(const py::handle& value, const std::string& where) {
  py::array_t<double, py::array::c_style | py::array::forcecast> a;
  try {
    a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a || a.ndim() != 1 || a.shape(0) != 6) throw InputError(where + ": expected 6 numbers");
  Vec6 v;
  for (int k = 0; k < 6; ++k) v(k) = a.at(k);
  return v;
}

/// A time argument [s]: a finite number (an int or a float, not a bool).
double time_argument(const py::handle& value, const char* where) {
  const std::optional<double> v = number_value(value);
  if (!v || !std::isfinite(*v))
    throw InputError(std::string(where) + ": expected a finite number of seconds");
  return *v;
}

py::dict reference_dict(const ReferenceSample& ref) {
  py::dict d;
  d["q_d"] = vector_array(ref.q_d);
  d["qdot_d"] = vector_array(ref.qdot_d);
  d["qddot_d"] = vector_array(ref.qddot_d);
  return d;
}

/// The reference at t: the scenario's (None), or a mapping q_d, qdot_d, qddot_d.
ReferenceSample reference_argument(const py::handle& value, const ReferenceSpec& spec, double t) {
  if (value.is_none()) return evaluate_reference(spec, t);
  if (!PyDict_Check(value.ptr()))
    throw InputError(
        "SampledController.step: reference: expected None (the scenario's reference) or a dict "
        "with q_d, qdot_d, qddot_d (6 numbers each)");
  const py::dict d = py::reinterpret_borrow<py::dict>(value);
  ReferenceSample ref;
  for (const char* key : {"q_d", "qdot_d", "qddot_d"})
    if (!d.contains(key))
      throw InputError(std::string("SampledController.step: reference.") + key +
                       ": required key is missing");
  ref.q_d = six_argument(d["q_d"], "SampledController.step: reference.q_d");
  ref.qdot_d = six_argument(d["qdot_d"], "SampledController.step: reference.qdot_d");
  ref.qddot_d = six_argument(d["qddot_d"], "SampledController.step: reference.qddot_d");
  return ref;
}

const char* controller_status_name(SampledController::Status s) {
  switch (s) {
    case SampledController::Status::kOk: return "ok";
    case SampledController::Status::kDegenerateFormation: return "degenerate_formation";
    case SampledController::Status::kNonFiniteCommand: return "non_finite";
  }
  return "unknown";
}

/// The Python object: the controller and the scenario's reference.
struct PyController {
  ReferenceSpec reference;
  SampledController controller;
};

PyController make_controller(const py::object& scenario_arg, const py::object& sample_time,
                             const py::object& controller_name) {
  std::string source;
  const Scenario s = scenario_argument(scenario_arg, controller_argument(controller_name),
                                       "formtune.SampledController", source);
  double Ts = 0.0;
  if (!sample_time.is_none()) {
    const std::optional<double> v = number_value(sample_time);
    if (!v)
      throw InputError("formtune.SampledController: sample_time: expected a finite number > 0");
    Ts = *v;
  } else if (s.simulation.sample_time_s) {
    Ts = *s.simulation.sample_time_s;
  } else {
    throw InputError(
        "formtune.SampledController: sample_time: required (the scenario has no "
        "simulation.sample_time)");
  }
  if (!(std::isfinite(Ts) && Ts > 0.0))
    throw InputError("formtune.SampledController: sample_time: expected a finite number > 0");
  return PyController{s.reference, SampledController(cascade_config(s), Ts)};
}

/// {"d1": …, …, "theta": …} in the order of q.
py::dict per_variable(const Vec6& v) {
  py::dict d;
  for (int k = 0; k < 6; ++k) d[py::str(kFormationNames[k])] = v(k);
  return d;
}

py::dict metrics_dict(const Metrics& m) {
  py::dict d;
  d["ise"] = per_variable(m.ise);
  d["iae"] = per_variable(m.iae);
  d["itae"] = per_variable(m.itae);
  d["effort"] = m.effort;
  return d;
}

/// The Python SampledPlant: the plant and the lock that makes its calls take
/// turns. advance() runs without the GIL (other Python threads go on), so
/// without the lock a second thread's advance() or reset() on the same plant
/// would run at the same time and corrupt it.
struct PyPlant {
  explicit PyPlant(const Scenario& scenario) : plant(scenario) {}
  SampledPlant plant;
  std::mutex mutex;
};

/// f(plant) under the plant's lock. Waits for the lock without the GIL, so
/// that the thread inside advance() (which holds the lock, not the GIL) and
/// every other Python thread can go on meanwhile.
template <typename F>
auto with_plant(PyPlant& p, F&& f) {
  std::unique_lock<std::mutex> lock(p.mutex, std::try_to_lock);
  if (!lock.owns_lock()) {
    py::gil_scoped_release release;
    lock.lock();
  }
  return f(p.plant);
}

}  // namespace

void bind_sampled(py::module_& m) {
  py::class_<PyController>(m, "SampledController", R"doc(
The sampled mode's discrete cascade (docs/model.md §5.2), as a robot runs it.

    SampledController(scenario, sample_time=None, controller=None)

scenario: a path, a preset name or a scenario dict (its controller, gains,
robot.a, robot.phi_model, saturation and reference are used); sample_time:
the period Ts [s] (default: the scenario's simulation.sample_time);
controller: replaces controller.name.

Call step() once per sample t_k = k Ts with the measured robot states and
send the returned U_ref to the robots, held until the next sample. The
controller keeps z_F, z_V and the previous U_c; reset() starts over.
A loop of step() and SampledPlant.advance() is what simulate() runs in
sampled mode, to the bit.
)doc")
      .def(py::init(&make_controller), py::arg("scenario"), py::arg("sample_time") = py::none(),
           py::arg("controller") = py::none())
      .def(
          "reset", [](PyController& c) { c.controller.reset(); },
          "Back to before the first sample: z_F = z_V = 0, no previous U_c, status ok.")
      .def(
          "step",
          [](PyController& c, const py::handle& t_arg, const py::handle& robots,
             const py::handle& reference) {
            const double t = time_argument(t_arg, "SampledController.step: t");
            const std::array<RobotState, 3> states =
                robots_argument(robots, "SampledController.step");
            const ReferenceSample ref = reference_argument(reference, c.reference, t);
            return vector_array(c.controller.step(t, states, ref).U_ref);
          },
          py::arg("t"), py::arg("robots"), py::arg("reference") = py::none(), R"doc(
One sample at time t [s]: robots is a (3, 5) array of x, y, psi, u, w of
robots 1, 2, 3 (SampledPlant.state); reference is None (the scenario's
reference at t) or a dict with q_d, qdot_d, qddot_d (6 values each).
Returns U_ref, a float64 array (6,) = [u_ref1 w_ref1 u_ref2 w_ref2 u_ref3 w_ref3].
Check .ok after every step: a degenerate formation or a non-finite command
returns zeros (stop) and latches until reset().
)doc")
      .def(
          "reference",
          [](const PyController& c, const py::handle& t) {
            return reference_dict(evaluate_reference(
                c.reference, time_argument(t, "SampledController.reference: t")));
          },
          py::arg("t"),
          "The scenario's reference at t: dict of q_d, qdot_d, qddot_d (arrays (6,)).")
      .def_property_readonly(
          "ok", [](const PyController& c) { return c.controller.ok(); },
          "False once a step failed (degenerate formation, non-finite command); latches until "
          "reset().")
      .def_property_readonly(
          "status",
          [](const PyController& c) { return controller_status_name(c.controller.status()); },
          "'ok', 'degenerate_formation' or 'non_finite'.")
      .def_property_readonly(
          "failure_reason", [](const PyController& c) { return c.controller.failure_reason(); },
          "'' when ok, else why the last step failed.")
      .def_property_readonly(
          "output",
          [](const PyController& c) {
            const ControlOutput& o = c.controller.output();
            py::dict d;
            d["q"] = vector_array(o.q);
            d["q_error"] = vector_array(o.q_error);
            d["U_c"] = vector_array(o.U_c);
            d["Udot_c"] = vector_array(o.Udot_c);
            d["U_ref"] = vector_array(o.U_ref);
            return d;
          },
          "The last step's q, q_error (theta wrapped), U_c, Udot_c, U_ref (arrays (6,)).")
      .def_property_readonly(
          "z_F", [](const PyController& c) { return vector_array(c.controller.z_F()); },
          "The formation controller's internal state z_F (float64 array (6,)); zeros after "
          "reset().")
      .def_property_readonly(
          "z_V", [](const PyController& c) { return vector_array(c.controller.z_V()); },
          "The velocity controller's internal state z_V (float64 array (6,)); zeros after reset().")
      .def_property_readonly(
          "samples", [](const PyController& c) { return c.controller.samples(); },
          "Steps since construction or reset() (the next step's k).")
      .def_property_readonly(
          "sample_time", [](const PyController& c) { return c.controller.sample_time_s(); },
          "The sample period Ts [s].");

  py::class_<PyPlant>(m, "SampledPlant", R"doc(
The three simulated robots of a scenario as a plant stepped under a held
command (docs/model.md §5.2, §5.3), with the metric integrals of §6.

    SampledPlant(scenario)

scenario: a path, a preset name or a scenario dict (robots, initial poses,
reference for the metrics, tolerances, disturbance; its controller is not
used). advance(U_ref, t_to) integrates to t_to exactly with U_ref held (the
sampled mode's Dormand–Prince, restarted at each call); .state is what the
robots' sensors would measure. One plant may be shared between threads:
its calls take turns (advance() lets other Python threads run meanwhile).
)doc")
      .def(py::init([](const py::object& scenario) {
             std::string source;
             return std::make_unique<PyPlant>(
                 scenario_argument(scenario, std::nullopt, "formtune.SampledPlant", source));
           }),
           py::arg("scenario"))
      .def(
          "reset", [](PyPlant& p) { with_plant(p, [](SampledPlant& s) { s.reset(); }); },
          "Back to t = 0, the initial states, zero metrics, status ok.")
      .def(
          "advance",
          [](PyPlant& p, const py::handle& U_ref, const py::handle& t_to_arg) {
            const double t_to = time_argument(t_to_arg, "SampledPlant.advance: t_to");
            const Vec6 u = six_argument(U_ref, "SampledPlant.advance: U_ref");
            SimulationStatus status;
            {
              // Without the GIL, and alone on this plant: another thread's
              // call on it waits for the lock, its other Python code runs.
              py::gil_scoped_release release;
              const std::lock_guard<std::mutex> lock(p.mutex);
              status = p.plant.advance(u, t_to);
            }
            return std::string(status_name(status));
          },
          py::arg("U_ref"), py::arg("t_to"), R"doc(
Hold U_ref (6 values) from .time to t_to [s] and integrate there. Returns
the status: 'ok', or the failure kind ('integrator_failure', 'non_finite',
...) with .message; after a failure the plant stays where it stopped until
reset(). InputError if t_to <= .time.
)doc")
      .def_property_readonly(
          "time",
          [](PyPlant& p) { return with_plant(p, [](SampledPlant& s) { return s.time_s(); }); },
          "The plant's time [s]: 0 after reset(), then the last advance()'s t_to.")
      .def_property_readonly(
          "state",
          [](PyPlant& p) {
            return robots_array(with_plant(p, [](SampledPlant& s) { return s.robots(); }));
          },
          "(3, 5) float64 array: x, y, psi, u, w of robots 1, 2, 3 at .time.")
      .def_property_readonly(
          "metrics",
          [](PyPlant& p) {
            return metrics_dict(with_plant(p, [](SampledPlant& s) { return s.metrics(); }));
          },
          "ise, iae, itae (dicts keyed d1 … theta) and effort over [0, .time].")
      .def_property_readonly(
          "phi",
          [](PyPlant& p) {
            return vector_array(with_plant(p, [](SampledPlant& s) { return Phi(s.plant_phi()); }));
          },
          "The plant's parameters now (disturbed after the disturbance time).")
      .def_property_readonly(
          "ok", [](PyPlant& p) { return with_plant(p, [](SampledPlant& s) { return s.ok(); }); },
          "status == 'ok': no advance() has failed since reset().")
      .def_property_readonly(
          "status",
          [](PyPlant& p) {
            return std::string(
                status_name(with_plant(p, [](SampledPlant& s) { return s.status(); })));
          },
          "'ok', or the failure kind ('integrator_failure', 'non_finite', ...) of the failed "
          "advance().")
      .def_property_readonly(
          "message",
          [](PyPlant& p) { return with_plant(p, [](SampledPlant& s) { return s.message(); }); },
          "'' when ok, else 't = <t> s: <reason>'.")
      .def_property_readonly(
          "failure_time",
          [](PyPlant& p) {
            const auto [ok, t] = with_plant(
                p, [](SampledPlant& s) { return std::make_pair(s.ok(), s.failure_time_s()); });
            return ok ? py::object(py::none()) : py::object(py::float_(t));
          },
          "When the plant failed [s], or None when ok.")
      .def_property_readonly(
          "steps",
          [](PyPlant& p) { return with_plant(p, [](SampledPlant& s) { return s.steps(); }); },
          "Accepted integrator steps since reset(), summed over advance() calls.")
      .def_property_readonly(
          "rhs_evaluations",
          [](PyPlant& p) {
            return with_plant(p, [](SampledPlant& s) { return s.rhs_evaluations(); });
          },
          "Right-hand-side evaluations since reset().")
      .def_property_readonly(
          "restarts",
          [](PyPlant& p) { return with_plant(p, [](SampledPlant& s) { return s.restarts(); }); },
          "Integrator (re)starts since reset(): one per advance(), two when a "
          "disturbance time splits it.");
}

}  // namespace formtune::python
