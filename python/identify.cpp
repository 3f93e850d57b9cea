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
IdentificationLog log_argument(const py::handle& item, const std::string& function,
                               const std::string& argument) {
  if (is_path(item)) return read_identification_log(path_text(item, function, argument));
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

identification::IdentificationReport identify_py(
    const py::list& logs_arg, const py::list& validate_arg, const std::string& method,
    const std::string& loss, const py::object& loss_scale, const std::map<std::string, double>& fix,
    const py::object& segment, const py::object& max_iterations, const py::object& delay) {
  const std::string function = "formtune.identify";
  identification::IdentificationSettings options;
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
  for (const auto& item : logs_arg) logs.push_back(log_argument(item, "formtune.identify", "logs"));
  for (const auto& item : validate_arg)
    validation.push_back(log_argument(item, "formtune.identify", "validate"));

  RunControl control;
  identification::IdentifyOptions run;
  run.stop = &control.stop;
  FLAGS_minloglevel = google::GLOG_FATAL;  // Ceres logs through glog; the result says what matters
  return run_released(control,
                      [&] { return identification::identify(logs, validation, options, run); });
}

void save_text_py(const py::object& path, const std::string& text) {
  write_file_atomically(path_text(path, "formtune.IdentificationResult.save", "path"), text,
                        "identified-robot file");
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

py::dict read_log_py(const py::object& path) {
  return log_dict(read_identification_log(path_text(path, "formtune.read_log", "path")));
}

void write_log_py(const py::object& path, const py::tuple& log,
                  const std::vector<std::string>& comments) {
  const std::string file = path_text(path, "formtune.write_log", "path");
  std::ostringstream text;
  write_identification_log(text, log_argument(log, "formtune.write_log", "log"), comments);
  write_file_atomically(file, text.str(), "identification log");
}

py::dict excite_py(const std::vector<double>& phi_values, const std::string& signal,
                   const py::object& replay, const py::dict& numbers, const py::object& seed,
                   const std::vector<double>& initial) {
  identification::ExcitationSettings o;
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
  const CommandLog commands = is_replay
                                  ? read_command_log(path_text(replay, "formtune.excite", "replay"))
                                  : identification::make_commands(o);
  const IdentificationLog log = identification::excite(phi, commands, o);
  return log_dict(log);
}

std::vector<double> robot_phi_py(const py::object& path) {
  const Phi phi = read_identified_robot(path_text(path, "formtune.excite", "robot")).phi;
  return std::vector<double>(phi.data(), phi.data() + 6);
}

/// The identification library's report and its parts as read-only classes.
void bind_identification_report(py::module_& m) {
  using namespace identification;
  py::class_<ChannelFit>(m, "ChannelFit",
                         "identification::ChannelFit: the fit of one velocity channel "
                         "(simulated minus measured).")
      .def_readonly("nrmse_pct", &ChannelFit::nrmse_pct,
                    "100 rms / std(measured) [%], None for a constant signal.")
      .def_readonly("rms", &ChannelFit::rms, "RMS residual [m/s] or [rad/s].")
      .def_readonly("mean", &ChannelFit::mean, "Mean residual.")
      .def_readonly("max_abs", &ChannelFit::max_abs, "Largest |residual|.")
      .def_readonly("outliers", &ChannelFit::outliers, "Residuals beyond 4 noise deviations.");
  py::class_<Whiteness>(m, "Whiteness",
                        "identification::Whiteness: a residual channel's autocorrelation and "
                        "Ljung-Box test.")
      .def_readonly("autocorrelation", &Whiteness::autocorrelation, "r_1 .. r_L.")
      .def_readonly("lag_p_values", &Whiteness::lag_p_values,
                    "Two-sided p-value of each of r_1 .. r_L against white noise.")
      .def_readonly("lags_outside_band", &Whiteness::lags_outside_band, "Lags beyond the band.")
      .def_readonly("ljung_box_q", &Whiteness::ljung_box_q, "The portmanteau Q.")
      .def_readonly("p_value", &Whiteness::p_value, "Its p-value (reported, not the verdict).")
      .def_readonly("rejected_lags", &Whiteness::rejected_lags,
                    "The lags the Holm test over both channels rejects.")
      .def_readonly("white", &Whiteness::white, "rejected_lags is empty.");
  py::class_<CrossCorrelation>(m, "CrossCorrelation",
                               "identification::CrossCorrelation: a residual channel against a "
                               "command at lags -L..L.")
      .def_readonly("residual", &CrossCorrelation::residual, "\"u\" or \"w\".")
      .def_readonly("command", &CrossCorrelation::command, "\"u_ref\" or \"w_ref\".")
      .def_readonly("values", &CrossCorrelation::values, "At lags -L..L.")
      .def_readonly("max_abs", &CrossCorrelation::max_abs, "The largest |value|.")
      .def_readonly("max_lag", &CrossCorrelation::max_lag, "Its lag.")
      .def_readonly("statistic", &CrossCorrelation::statistic, "The portmanteau S.")
      .def_readonly("p_value", &CrossCorrelation::p_value, "Its p-value.")
      .def_readonly("uncorrelated", &CrossCorrelation::uncorrelated, "Not significant.");
  py::class_<Adequacy>(m, "Adequacy",
                       "identification::Adequacy: are the residuals white and independent of "
                       "the commands?")
      .def_readonly("samples", &Adequacy::samples, "Residuals tested.")
      .def_readonly("lags", &Adequacy::lags, "L.")
      .def_readonly("band", &Adequacy::band, "1.96 / sqrt(n).")
      .def_readonly("alpha", &Adequacy::alpha, "The level of each verdict.")
      .def_readonly("hypotheses", &Adequacy::hypotheses,
                    "2L: the lags of u and w that the whiteness verdict tests (Holm).")
      .def_readonly("p_value", &Adequacy::p_value,
                    "The whiteness verdict's Holm-adjusted p-value: white iff > alpha.")
      .def_readonly("p_value_channel", &Adequacy::p_value_channel,
                    "\"u\" or \"w\": the channel of the smallest lag p-value.")
      .def_readonly("p_value_lag", &Adequacy::p_value_lag, "Its lag.")
      .def_readonly("u", &Adequacy::u, "Whiteness of the u residuals.")
      .def_readonly("w", &Adequacy::w, "Whiteness of the w residuals.")
      .def_readonly("cross", &Adequacy::cross, "(u, u_ref), (u, w_ref), (w, u_ref), (w, w_ref).")
      .def_readonly("white", &Adequacy::white, "No lag of either channel rejected.")
      .def_readonly("uncorrelated_with_commands", &Adequacy::uncorrelated_with_commands,
                    "No residual correlated with a command.");
  py::class_<LogFit>(m, "LogFit",
                     "identification::LogFit: one log's measured velocities beside the "
                     "model's simulation of them.")
      .def_readonly("source", &LogFit::source, "The log's name.")
      .def_property_readonly(
          "t_s", [](const LogFit& l) { return to_array(l.t_s); }, "Sample times [s].")
      .def_property_readonly(
          "u_ref", [](const LogFit& l) { return to_array(l.u_ref); }, "Commanded u [m/s].")
      .def_property_readonly(
          "w_ref", [](const LogFit& l) { return to_array(l.w_ref); }, "Commanded w [rad/s].")
      .def_property_readonly(
          "u_measured", [](const LogFit& l) { return to_array(l.u_measured); }, "Measured u.")
      .def_property_readonly(
          "w_measured", [](const LogFit& l) { return to_array(l.w_measured); }, "Measured w.")
      .def_property_readonly(
          "u_simulated", [](const LogFit& l) { return to_array(l.u_simulated); }, "Simulated u.")
      .def_property_readonly(
          "w_simulated", [](const LogFit& l) { return to_array(l.w_simulated); }, "Simulated w.")
      .def_property_readonly(
          "initial_state",
          [](const LogFit& l) { return py::make_tuple(l.initial_state(0), l.initial_state(1)); },
          "The fitted (u, w) at the first sample.")
      .def_readonly("u", &LogFit::u, "This log's ChannelFit of u.")
      .def_readonly("w", &LogFit::w, "This log's ChannelFit of w.")
      .def_readonly("adequacy", &LogFit::adequacy, "This log's Adequacy.");
  py::class_<FitQuality>(m, "FitQuality", "identification::FitQuality: the fit over a set of logs.")
      .def_readonly("u", &FitQuality::u, "ChannelFit of u over all the logs.")
      .def_readonly("w", &FitQuality::w, "ChannelFit of w over all the logs.")
      .def_readonly("adequacy", &FitQuality::adequacy, "The pooled Adequacy.")
      .def_readonly("samples", &FitQuality::samples, "Samples in all.")
      .def_readonly("files", &FitQuality::files, "The logs' names.")
      .def_readonly("logs", &FitQuality::logs, "A LogFit per log.");
  py::class_<SolverStage>(m, "SolverStage", "identification::SolverStage: one Ceres solve.")
      .def_readonly("name", &SolverStage::name, "\"multiple shooting\", …")
      .def_readonly("iterations", &SolverStage::iterations, "Iterations.")
      .def_readonly("initial_cost", &SolverStage::initial_cost, "Ceres cost before.")
      .def_readonly("final_cost", &SolverStage::final_cost, "Ceres cost after.")
      .def_readonly("termination", &SolverStage::termination, "Why it stopped.")
      .def_readonly("time_s", &SolverStage::time_s, "Wall time [s].");
  py::class_<IdentificationReport>(m, "IdentificationReport",
                                   "identification::IdentificationReport: what the library's "
                                   "identify() returns; formtune.IdentificationResult reads it.")
      .def_property_readonly(
          "method",
          [](const IdentificationReport& r) { return std::string(method_name(r.method)); },
          "\"output-error\" or \"equation-error\".")
      .def_property_readonly(
          "loss", [](const IdentificationReport& r) { return std::string(loss_name(r.loss)); },
          "\"none\", \"huber\" or \"cauchy\".")
      .def_readonly("loss_scale", &IdentificationReport::loss_scale,
                    "The robust loss' scale in noise deviations.")
      .def_property_readonly(
          "phi", [](const IdentificationReport& r) { return vector_array(r.phi); },
          "The estimate of phi1 … phi6, a float64 array (6,).")
      .def_property_readonly(
          "equation_error_phi",
          [](const IdentificationReport& r) { return vector_array(r.equation_error_phi); },
          "The first (equation-error) estimate, a float64 array (6,).")
      .def_readonly("delay_s", &IdentificationReport::delay_s,
                    "The command dead time [s], None when not modelled.")
      .def_readonly("delay_at_bound", &IdentificationReport::delay_at_bound,
                    "The estimated dead time is on its search bound: not an estimate.")
      .def_readonly("delay_estimated", &IdentificationReport::delay_estimated,
                    "The dead time was estimated (else given).")
      .def_readonly("delay_std_error", &IdentificationReport::delay_std_error,
                    "Its standard error, or None.")
      .def_readonly("delay_ci95", &IdentificationReport::delay_ci95,
                    "Its 95% interval (low, high), or None.")
      .def_readonly("std_error", &IdentificationReport::std_error,
                    "6 standard errors, None where undetermined.")
      .def_readonly("ci95", &IdentificationReport::ci95, "6 95% intervals (low, high) or None.")
      .def_property_readonly(
          "covariance", [](const IdentificationReport& r) { return matrix_array(r.covariance); },
          "The covariance of phi, a float64 array (6, 6).")
      .def_readonly("correlation", &IdentificationReport::correlation,
                    "6 x 6 correlations, None where undefined.")
      .def_readonly("fixed", &IdentificationReport::fixed, "6 bools: held by `fix`.")
      .def_readonly("unidentifiable", &IdentificationReport::unidentifiable,
                    "Parameter names held or barely determined.")
      .def_readonly("reasons", &IdentificationReport::reasons, "(name, why) pairs.")
      .def_readonly("residual_variance", &IdentificationReport::residual_variance,
                    "Of the normalized residuals.")
      .def_readonly("noise_u", &IdentificationReport::noise_u, "Noise estimate of u [m/s].")
      .def_readonly("noise_w", &IdentificationReport::noise_w, "Noise estimate of w [rad/s].")
      .def_readonly("fit", &IdentificationReport::fit, "FitQuality on the fitting logs.")
      .def_readonly("validation", &IdentificationReport::validation,
                    "FitQuality on the validation logs, or None.")
      .def_readonly("samples", &IdentificationReport::samples, "Samples fitted.")
      .def_readonly("stages", &IdentificationReport::stages, "A SolverStage per solve.")
      .def_property_readonly(
          "status",
          [](const IdentificationReport& r) { return std::string(status_name(r.status)); },
          "\"ok\" or \"interrupted\".")
      .def_readonly("message", &IdentificationReport::message, "Empty when ok.")
      .def_property_readonly(
          "interrupted",
          [](const IdentificationReport& r) {
            return r.status == identification::IdentificationStatus::kInterrupted;
          },
          "status == \"interrupted\": stopped, the best estimate so far.")
      .def(
          "to_json",
          [](const IdentificationReport& r) { return to_python(identification_json(r)); },
          "The object `formtune identify --json` prints (\"out\" null; "
          "formats/identification_json.hpp).")
      .def(
          "robot_yaml",
          [](const IdentificationReport& r) {
            return identified_robot_yaml(identified_robot_of(r));
          },
          "The identified-robot file's text (what `identify --out` writes).");
}

}  // namespace

void bind_identify(py::module_& m) {
  bind_identification_report(m);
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
