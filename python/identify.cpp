// formtune.identify, excite, read_log and write_log: Ceres identification of
// phi from logs (paths, or arrays checked by formtune/__init__.py), with the
// GIL released and Ctrl-C keeping the best estimate so far.
#include <glog/logging.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <map>
#include <sstream>

#include "arguments.hpp"
#include "arrays.hpp"
#include "bindings.hpp"
#include "convert.hpp"
#include "formtune/formats/identification_json.hpp"
#include "formtune/formats/identification_log.hpp"
#include "formtune/formats/identified_robot.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/tuning/identification/excitation.hpp"
#include "formtune/tuning/identification/identification.hpp"
#include "run_control.hpp"

namespace py = pybind11;

namespace formtune::python {
namespace {

/// A log from a path, or from ("label", t, u_ref, w_ref, u, w) as checked by
/// the Python side (equal lengths, finite, t increasing).
IdentificationLog log_argument(const py::handle& item) {
  if (is_path(item)) return read_identification_log(path_text(item));
  const py::tuple t = py::reinterpret_borrow<py::tuple>(item);
  IdentificationLog log;
  log.source = t[0].cast<std::string>();
  log.t = t[1].cast<std::vector<double>>();
  log.u_ref = t[2].cast<std::vector<double>>();
  log.w_ref = t[3].cast<std::vector<double>>();
  log.u = t[4].cast<std::vector<double>>();
  log.w = t[5].cast<std::vector<double>>();
  return log;
}

py::dict channel_dict(const identification::ChannelFit& c) {
  py::dict d;
  d["nrmse"] = c.nrmse_pct ? py::object(py::float_(*c.nrmse_pct)) : py::object(py::none());
  d["rms"] = c.rms;
  d["mean"] = c.mean;
  d["max_abs"] = c.max_abs;
  d["outliers"] = c.outliers;
  return d;
}

/// Per log: the fit quality of that log alone and its measured and simulated series.
py::dict fit_series(const identification::FitQuality& q) {
  py::dict out;
  for (const auto& log : q.logs) {
    py::dict d;
    d["u_fit"] = channel_dict(log.u);
    d["w_fit"] = channel_dict(log.w);
    d["initial_state"] = py::make_tuple(log.initial_state(0), log.initial_state(1));
    d["t"] = to_array(log.t_s);
    d["u_ref"] = to_array(log.u_ref);
    d["w_ref"] = to_array(log.w_ref);
    d["u"] = to_array(log.u_measured);
    d["w"] = to_array(log.w_measured);
    d["u_sim"] = to_array(log.u_simulated);
    d["w_sim"] = to_array(log.w_simulated);
    out[py::str(log.source)] = d;
  }
  return out;
}

py::dict identify_py(const py::list& logs_arg, const py::list& validate_arg,
                     const std::string& method, const std::string& loss,
                     const py::object& loss_scale, const std::map<std::string, double>& fix,
                     const py::object& segment, const py::object& max_iterations,
                     const py::object& delay) {
  const std::string function = "formtune.identify";
  identification::IdentificationOptions options;
  if (method == "output-error")
    options.method = identification::Method::kOutputError;
  else if (method == "equation-error")
    options.method = identification::Method::kEquationError;
  else
    fail_argument(function, "method",
                  "expected output-error or equation-error, got '" + method + "'");
  if (loss == "none")
    options.loss = identification::Loss::kNone;
  else if (loss == "huber")
    options.loss = identification::Loss::kHuber;
  else if (loss == "cauchy")
    options.loss = identification::Loss::kCauchy;
  else
    fail_argument(function, "loss",
                  "expected None, 'none', 'huber' or 'cauchy', got '" + loss + "'");
  if (!loss_scale.is_none())
    options.loss_scale = positive_argument(loss_scale, function, "loss_scale");
  if (!segment.is_none())
    options.shooting_segment_s = positive_argument(segment, function, "segment");
  if (const auto n = whole_number_argument(max_iterations, function, "max_iterations"))
    options.max_iterations = *n;
  for (const auto& [name, value] : fix) {
    int index = -1;
    for (int i = 0; i < 6; ++i)
      if (name == kPhiNames[i]) index = i;
    if (index < 0) fail_argument(function, "fix." + name, "expected a parameter name phi1 .. phi6");
    if (!std::isfinite(value)) fail_argument(function, "fix." + name, "expected a finite number");
    if (index < 2 && !(value > 0.0))
      fail_argument(function, "fix." + name, "expected a number > 0 (" + name + " divides)");
    options.fixed[static_cast<std::size_t>(index)] = value;
  }
  if (py::isinstance<py::str>(delay)) {
    if (delay.cast<std::string>() != "auto")
      fail_argument(function, "delay",
                    "expected None, 'auto' or a number of seconds, got " + describe(delay));
    if (options.method == identification::Method::kEquationError)
      fail_argument(function, "delay",
                    "'auto' is estimated by output error only (use method='output-error' "
                    "or give the dead time in seconds)");
    options.estimate_delay = true;
  } else if (!delay.is_none()) {
    const double v = number_value(delay).value_or(-1.0);
    if (!(std::isfinite(v) && v >= 0.0 && v <= options.max_delay_s))
      fail_argument(function, "delay",
                    "expected None, 'auto' or a number of seconds in [0, " +
                        py::repr(py::float_(options.max_delay_s)).cast<std::string>() + "], got " +
                        describe(delay));
    options.delay_s = v;
  }
  std::vector<IdentificationLog> logs, validation;
  for (const auto& item : logs_arg) logs.push_back(log_argument(item));
  for (const auto& item : validate_arg) validation.push_back(log_argument(item));

  RunControl control;
  options.stop = &control.stop;
  FLAGS_minloglevel = google::GLOG_FATAL;  // Ceres logs through glog; the result says what matters
  const identification::IdentificationReport report =
      run_released(control, [&] { return identification::identify(logs, validation, options); });

  py::dict out = to_python(identification_json(report)).cast<py::dict>();
  out["robot_yaml"] = identified_robot_yaml(identified_robot_of(report));
  out["fit_series"] = fit_series(report.fit);
  out["validation_series"] =
      report.validation ? py::object(fit_series(*report.validation)) : py::object(py::none());
  out["stopped_by"] = control.signal_seen.load() ? py::object(py::str("KeyboardInterrupt"))
                                                 : py::object(py::none());
  return out;
}

void save_text_py(const std::string& path, const std::string& text) {
  write_file_atomically(path, text, "identified-robot file");
}

py::dict log_dict(const IdentificationLog& log) {
  py::dict d;
  d["t"] = to_array(log.t);
  d["u_ref"] = to_array(log.u_ref);
  d["w_ref"] = to_array(log.w_ref);
  d["u"] = to_array(log.u);
  d["w"] = to_array(log.w);
  return d;
}

py::dict read_log_py(const std::string& path) { return log_dict(read_identification_log(path)); }

void write_log_py(const std::string& path, const py::tuple& log,
                  const std::vector<std::string>& comments) {
  std::ostringstream text;
  write_identification_log(text, log_argument(log), comments);
  write_file_atomically(path, text.str(), "identification log");
}

py::dict excite_py(const std::vector<double>& phi_values, const std::string& signal,
                   const py::object& replay, const py::dict& numbers, const py::object& seed,
                   const std::vector<double>& initial) {
  identification::ExcitationOptions o;
  const std::optional<std::uint64_t> seed_value = whole_value(seed, 0, UINT64_MAX);
  if (!seed_value)
    fail_argument("formtune.excite", "seed",
                  "expected a whole number in [0, " + std::to_string(UINT64_MAX) + "], got " +
                      describe(seed));
  const bool is_replay = !replay.is_none();
  o.signal = is_replay           ? identification::Signal::kReplay
             : signal == "steps" ? identification::Signal::kSteps
             : signal == "chirp" ? identification::Signal::kChirp
             : signal == "prbs"
                 ? identification::Signal::kPrbs
                 : (fail_argument("formtune.excite", "signal",
                                  "expected 'steps', 'prbs' or 'chirp', got '" + signal + "'"),
                    identification::Signal::kPrbs);
  auto number = [&](const char* key, double fallback) {
    return numbers.contains(key) && !numbers[key].is_none() ? numbers[key].cast<double>()
                                                            : fallback;
  };
  o.duration_s = number("duration", is_replay ? 0.0 : 120.0);
  o.rate_hz = number("rate", o.rate_hz);
  o.u_max = number("u_max", o.u_max);
  o.w_max = number("w_max", o.w_max);
  o.hold_s = number("hold", o.hold_s);
  o.chirp_f0_hz = number("f0", o.chirp_f0_hz);
  o.chirp_f1_hz = number("f1", o.chirp_f1_hz);
  o.noise_u = number("noise_u", o.noise_u);
  o.noise_w = number("noise_w", o.noise_w);
  o.seed = *seed_value;
  o.initial = Velocity(initial.at(0), initial.at(1));
  Phi phi;
  for (int i = 0; i < 6; ++i) phi[i] = phi_values.at(static_cast<std::size_t>(i));
  if (!(phi[0] > 0.0) || !(phi[1] > 0.0) || !phi.allFinite())
    fail_argument("formtune.excite", "phi", "expected 6 finite numbers with phi1 > 0 and phi2 > 0");
  const CommandLog commands =
      is_replay ? read_command_log(path_text(replay)) : identification::make_commands(o);
  const IdentificationLog log = identification::excite(phi, commands, o);
  return log_dict(log);
}

std::vector<double> robot_phi_py(const std::string& path) {
  const Phi phi = read_identified_robot(path).phi;
  return std::vector<double>(phi.data(), phi.data() + 6);
}

}  // namespace

void bind_identify(py::module_& m) {
  m.def("identify", &identify_py, py::arg("logs"), py::arg("validate"), py::arg("method"),
        py::arg("loss"), py::arg("loss_scale"), py::arg("fix"), py::arg("segment"),
        py::arg("max_iterations"), py::arg("delay"));
  m.def("excite", &excite_py, py::arg("phi"), py::arg("signal"), py::arg("replay"),
        py::arg("numbers"), py::arg("seed"), py::arg("initial"));
  m.def("robot_phi", &robot_phi_py, py::arg("path"));
  m.def("read_log", &read_log_py, py::arg("path"));
  m.def("write_log", &write_log_py, py::arg("path"), py::arg("log"), py::arg("comments"));
  m.def("save_text", &save_text_py, py::arg("path"), py::arg("text"));
}

}  // namespace formtune::python
