#include "formtune/formats/sweep_history.hpp"

#include <bit>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "formtune/models/errors.hpp"
#include "formtune/models/number_text.hpp"

namespace formtune::tuning {

namespace {

std::string cell_row(const SweepCell& c) {
  std::ostringstream row;
  row << c.controller << ',' << c.point << ',' << status_name(c.status);
  for (int j = 0; j < 6; ++j) row << ',' << number_text(c.metrics.ise(j));
  row << ',' << number_text(c.metrics.effort) << ',' << c.steps << ','
      << csv_field(c.message, true);
  return row.str();
}

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

}  // namespace

HistoryFormat sweep_history_format() {
  HistoryFormat f;
  f.kind = "sweep";
  f.noun = "sweep";
  f.corrupt_label = "sweep history";
  f.header = "controller,point,status,d1,d2,beta,xc,yc,theta,effort,steps,message";
  return f;
}

std::string sweep_history_row(const SweepCell& cell) { return cell_row(cell); }

std::string sweep_fingerprint(const SweepProblem& p) {
  std::string text;
  auto add = [&](double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%a;", v);
    text += buf;
  };
  auto add_vec = [&](const auto& m) {
    for (Eigen::Index i = 0; i < m.size(); ++i) add(m(i));
  };
  const Scenario& s = p.scenario;
  text += p.scenario_label + ";";
  add(s.robot.a_m);
  add_vec(s.robot.phi_model);
  if (s.robot.saturation) {
    add(s.robot.saturation->u_max);
    add(s.robot.saturation->w_max);
  }
  if (s.controller.anti_windup)
    text += "anti_windup;";  // absent when off: older histories still match
  add(s.simulation.duration_s);
  add(s.simulation.sample_time_s ? *s.simulation.sample_time_s : -1.0);
  add(s.simulation.rtol);
  add(s.simulation.atol);
  for (const auto& c : p.controllers) {
    text += c.label + ";" + cascade_name(c.kind) + ";";
    const Gains& g = c.gains;
    for_each_gain(g, [&](const GainInfo&, const auto& member) { add_vec(member); });
    add(static_cast<double>(static_cast<int>(g.switch_function)));
  }
  text += p.parameter_name() + ";";
  for (const auto& pt : p.points) {
    add(pt.value);
    add_vec(pt.phi);
    if (pt.disturbance) {
      add(pt.disturbance->time_s);
      add_vec(pt.disturbance->factor);
    }
    text += "|";
  }
  return fnv1a_hex(text);
}

SweepHistory load_sweep_history(const std::string& path, const SweepProblem& problem) {
  const HistoryFormat format = sweep_history_format();
  const HistoryText text = read_history(path, format, sweep_fingerprint(problem));
  SweepHistory h;
  h.path = path;
  const int n_points = static_cast<int>(problem.points.size());
  const int n_controllers = static_cast<int>(problem.controllers.size());
  h.cells.resize(static_cast<std::size_t>(n_points) * static_cast<std::size_t>(n_controllers));
  std::vector<std::string> f;
  for (std::size_t i = 0; i < text.rows.size(); ++i) {
    auto corrupt = [&](const std::string& why) { return corrupt_history(text, i, format, why); };
    if (!split_csv_line(text.rows[i], f) || f.size() != 12)
      throw corrupt("expected 12 comma-separated fields");
    SweepCell c;
    if (!parse_integer_field(f[0], c.controller) || !parse_integer_field(f[1], c.point) ||
        c.controller < 0 || c.controller >= n_controllers || c.point < 0 || c.point >= n_points)
      throw corrupt("controller and point must be indices of this sweep");
    bool known = false;
    for (SimulationStatus st : {SimulationStatus::kOk, SimulationStatus::kDegenerateFormation,
                                SimulationStatus::kIntegratorFailure, SimulationStatus::kNonFinite,
                                SimulationStatus::kDiverged})
      if (f[2] == status_name(st)) {
        c.status = st;
        known = true;
      }
    if (!known) throw corrupt("unknown status '" + f[2] + "'");
    const bool ok = c.status == SimulationStatus::kOk;
    for (int j = 0; j < 6; ++j) {
      const std::string& v = f[static_cast<std::size_t>(3 + j)];
      // A finished run has finite ISE >= 0 (a failed one keeps what it had).
      if (!parse_number_field(v, c.metrics.ise(j)) ||
          (ok && !(std::isfinite(c.metrics.ise(j)) && c.metrics.ise(j) >= 0.0)))
        throw corrupt("ISE '" + v + "' is not " + (ok ? "a finite number >= 0" : "a number"));
    }
    if (!parse_number_field(f[9], c.metrics.effort) ||
        (ok && !(std::isfinite(c.metrics.effort) && c.metrics.effort >= 0.0)) ||
        !parse_integer_field(f[10], c.steps) || c.steps < 0)
      throw corrupt("effort and steps must be numbers >= 0");
    c.message = f[11];
    if (ok != c.message.empty()) throw corrupt("the status and the message disagree");
    auto& slot = h.cells[static_cast<std::size_t>(c.controller * n_points + c.point)];
    if (slot) throw corrupt("the same simulation appears twice");
    slot = c;
    if (h.rows == 0) {
      h.first_cell = c.controller * n_points + c.point;
      h.first_line = text.lines[i];
    }
    ++h.rows;
  }
  return h;
}

void verify_sweep_history(const SweepProblem& problem, const SweepHistory& history) {
  if (history.rows == 0) return;
  const SweepCell& recorded = *history.cells.at(static_cast<std::size_t>(history.first_cell));
  SweepCell again = recorded;
  simulate_cell(problem, again, nullptr);
  bool same = again.status == recorded.status && again.steps == recorded.steps &&
              same_bits(again.metrics.effort, recorded.metrics.effort);
  for (int j = 0; j < 6; ++j)
    same = same && same_bits(again.metrics.ise(j), recorded.metrics.ise(j));
  if (!same)
    throw InputError(
        history.path + ":" + std::to_string(history.first_line) + ": simulation (controller " +
        std::to_string(recorded.controller) + ", point " + std::to_string(recorded.point) +
        ") re-simulates to other numbers than the history's: edited, or not this sweep's history");
}

}  // namespace formtune::tuning
