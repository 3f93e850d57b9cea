#include "formtune/formats/tuning_history.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "formtune/formats/atomic_file.hpp"
#include "formtune/formats/result_output.hpp"
#include "formtune/models/errors.hpp"
#include "formtune/models/number_text.hpp"
#include "formtune/tuning/gains/cost.hpp"
#include "formtune/tuning/gains/tuner.hpp"

namespace formtune::tuning {

namespace {

/// Canonical text of the problem: every number as a hex float (exact bits).
class Canon {
 public:
  Canon& operator<<(const std::string& s) {
    text_ += s;
    text_ += ';';
    return *this;
  }
  Canon& operator<<(const char* s) { return *this << std::string(s); }
  Canon& operator<<(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%a", v);
    return *this << std::string(buf);
  }
  Canon& operator<<(long long v) { return *this << std::to_string(v); }
  Canon& operator<<(int v) { return *this << std::to_string(v); }
  template <typename Derived>
  Canon& operator<<(const Eigen::DenseBase<Derived>& m) {
    *this << static_cast<int>(m.size());
    for (Eigen::Index i = 0; i < m.size(); ++i) *this << static_cast<double>(m.derived().data()[i]);
    return *this;
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

void add_gains(Canon& c, const Gains& g) {
  for_each_gain(g, [&](const GainInfo&, const auto& member) { c << member; });
  c << static_cast<int>(g.switch_function);
}

}  // namespace

std::string problem_fingerprint(const TuningProblem& p) {
  Canon c;
  c << "scenarios" << static_cast<int>(p.scenarios.size());
  for (const auto& ws : p.scenarios) {
    const Scenario& s = ws.scenario;
    c << ws.label << ws.weight << s.robot.a_m << s.robot.phi << s.robot.phi_model;
    if (s.robot.saturation)
      c << "saturated" << s.robot.saturation->u_max << s.robot.saturation->w_max;
    if (s.controller.anti_windup)
      c << "anti_windup";  // absent when off: older histories still match
    c << s.simulation.duration_s
      << (s.simulation.sample_time_s ? *s.simulation.sample_time_s : -1.0) << s.simulation.rtol
      << s.simulation.atol;
    if (s.disturbance) c << "disturbance" << s.disturbance->time_s << s.disturbance->factor;
    c << cascade_name(s.controller.kind);
    add_gains(c, s.controller.gains);
  }
  c << "cascades";
  for (CascadeKind k : p.cascades) c << cascade_name(k);
  c << "tune";
  for (const auto& g : p.tune)
    c << g.name << static_cast<int>(g.per_component) << static_cast<int>(g.scale) << g.lower
      << g.upper;
  c << "objective" << p.objective.weights << static_cast<int>(p.objective.aggregate)
    << p.objective.effort;
  if (p.robust) {
    const RobustOptions& r = *p.robust;
    c << "robust" << r.samples << r.phi_spread << static_cast<int>(r.aggregate)
      << static_cast<long long>(r.seed);
    if (r.from) c << "from" << r.from->mean << r.from->covariance;
    if (r.inflate != 1.0) c << "inflate" << r.inflate;  // absent at 1: older histories still match
  }
  c << "optimizer";
  for (const auto& a : p.optimizer.algorithms) c << a;
  c << p.optimizer.max_evaluations << p.optimizer.max_steps_ratio << p.optimizer.xtol_abs
    << p.optimizer.ftol_rel;
  return fnv1a_hex(c.text());
}

HistoryFormat tuning_history_format(const TuningProblem& problem) {
  HistoryFormat f;
  f.kind = "tune";
  f.noun = "tuning";
  f.corrupt_label = "history";
  f.family_prefix = "controller,evaluation,stage,algorithm,";
  f.header = "controller,evaluation,stage,algorithm";
  for (const auto& g : problem.tune)
    for (const auto& col : value_names(g)) f.header += "," + col;
  f.header += ",cost,ok,steps,seconds,failure";
  return f;
}

std::string history_fingerprint_line(const TuningProblem& problem) {
  return tuning_history_format(problem).fingerprint_prefix() + problem_fingerprint(problem);
}

std::string tuning_history_row(const TuningProblem& problem, const EvaluationRecord& rec) {
  std::ostringstream row;
  row << rec.controller << ',' << rec.index << ',' << rec.stage << ',' << rec.algorithm;
  for (const auto& g : problem.tune)
    for (const auto& c : value_names(g)) {
      row << ',';
      if (rec.values.size() == 0 || !rec.variables) continue;
      for (std::size_t i = 0; i < rec.variables->size(); ++i)
        if ((*rec.variables)[i].column == c)
          row << number_text(rec.values(static_cast<Eigen::Index>(i)));
    }
  const Evaluation& e = *rec.evaluation;
  row << ',' << number_text(e.cost) << ',' << (e.ok() ? 1 : 0) << ',' << e.steps << ','
      << format_number(e.seconds, 3) << ',';
  // The simulator's message may hold commas: quoted.
  if (!e.ok()) row << csv_field(std::string(status_name(e.status)) + ": " + e.message, true);
  return row.str();
}

ResumeHistory load_resume_history(const std::string& path, const TuningProblem& problem) {
  const HistoryFormat format = tuning_history_format(problem);
  const HistoryText text = read_history(path, format, problem_fingerprint(problem));
  ResumeHistory h;
  h.path = path;
  h.torn_last_line = text.torn_last_line;
  for (const auto& g : problem.tune)
    for (const auto& col : value_names(g)) h.columns.push_back(col);
  h.cascades.resize(problem.cascades.size());

  const std::size_t n_fields = 4 + h.columns.size() + 5;
  std::vector<std::string> f;
  int cascade = 0;
  for (std::size_t i = 0; i < text.rows.size(); ++i) {
    auto corrupt = [&](const std::string& why) { return corrupt_history(text, i, format, why); };
    if (!split_csv_line(text.rows[i], f) || f.size() != n_fields)
      throw corrupt("expected " + std::to_string(n_fields) + " comma-separated fields");
    HistoryRow row;
    row.line = text.lines[i];
    row.controller = f[0];
    if (!parse_integer_field(f[1], row.index) || !parse_integer_field(f[2], row.stage) ||
        row.stage < 0)
      throw corrupt("evaluation and stage must be integers");
    row.algorithm = f[3];
    for (std::size_t k = 0; k < h.columns.size(); ++k) {
      const std::string& v = f[4 + k];
      if (v.empty()) {
        row.columns.emplace_back();
        continue;
      }
      double x = 0.0;
      if (!parse_number_field(v, x))
        throw corrupt("column " + h.columns[k] + ": '" + v + "' is not a number");
      if (!std::isfinite(x))
        throw corrupt("column " + h.columns[k] + ": '" + v + "' is not a finite number");
      row.columns.emplace_back(x);
    }
    const std::size_t b = 4 + h.columns.size();
    // A replayed cost drives the optimizer: it must be a cost at all.
    if (!parse_number_field(f[b], row.cost) || !std::isfinite(row.cost) || row.cost < 0.0)
      throw corrupt("cost: '" + f[b] + "' is not a finite number >= 0");
    if (f[b + 1] != "0" && f[b + 1] != "1") throw corrupt("ok must be 0 or 1");
    row.ok = f[b + 1] == "1";
    if (!parse_integer_field(f[b + 2], row.steps) || row.steps < 0)
      throw corrupt("steps must be an integer >= 0");
    if (!parse_number_field(f[b + 3], row.seconds) || !std::isfinite(row.seconds))
      row.seconds = 0.0;
    const std::string& failure = f[b + 4];
    if (!failure.empty()) {
      const std::size_t colon = failure.find(": ");
      const std::string name = failure.substr(0, colon);
      for (SimulationStatus s : kFailureReasons)
        if (name == status_name(s)) row.failure = s;
      if (!row.failure) throw corrupt("unknown failure reason '" + name + "'");
      row.failure_message = colon == std::string::npos ? std::string() : failure.substr(colon + 2);
    }
    if (row.ok == row.failure.has_value()) throw corrupt("ok and failure disagree");
    // Rows come cascade after cascade, evaluations 0, 1, 2, … within each.
    while (cascade < static_cast<int>(problem.cascades.size()) &&
           row.controller != cascade_name(problem.cascades[static_cast<std::size_t>(cascade)]))
      ++cascade;
    if (cascade >= static_cast<int>(problem.cascades.size()))
      throw corrupt("controller '" + row.controller + "' is not next among the problem's cascades");
    auto& rows = h.cascades[static_cast<std::size_t>(cascade)];
    if (row.index != static_cast<int>(rows.size()))
      throw corrupt("evaluation " + std::to_string(row.index) + " where " +
                    std::to_string(rows.size()) + " was expected");
    rows.push_back(std::move(row));
    ++h.rows;
  }
  return h;
}

}  // namespace formtune::tuning

namespace formtune {

namespace {

/// The fields of one CSV line (RFC 4180 quoting: "" inside quotes is ").
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  return fields;
}

}  // namespace

std::vector<HistoryPoint> read_tuning_history(const std::filesystem::path& csv) {
  // Bounded and a regular file only, like every reader (a FIFO would block).
  std::istringstream in(io::read_input_file(csv, io::kMaxHistoryFileBytes, "history file"));
  std::string line;
  if (!std::getline(in, line)) throw InputError(csv.string() + ": empty history file");
  const std::vector<std::string> header = csv_fields(line);
  auto column = [&](const char* name) -> std::size_t {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw InputError(csv.string() + ": not a tuning history (no column '" + name +
                       "' in its header)");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t c_controller = column("controller"), c_evaluation = column("evaluation"),
                    c_stage = column("stage"), c_algorithm = column("algorithm"),
                    c_cost = column("cost"), c_ok = column("ok");
  std::vector<HistoryPoint> points;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line == "\r" || line[0] == '#') continue;  // e.g. the fingerprint line
    const std::vector<std::string> f = csv_fields(line);
    if (f.size() < header.size()) continue;  // a row cut short by a killed run
    HistoryPoint p;
    try {
      p.controller = f[c_controller];
      p.evaluation = std::stoi(f[c_evaluation]);
      p.stage = std::stoi(f[c_stage]);
      p.algorithm = f[c_algorithm];
      p.cost = f[c_cost].empty() ? std::numeric_limits<double>::quiet_NaN() : std::stod(f[c_cost]);
      p.ok = f[c_ok] == "1";
    } catch (const std::exception&) {
      throw InputError(csv.string() + ":" + std::to_string(line_number) + ": not a history row");
    }
    for (std::size_t c = c_algorithm + 1; c < c_cost; ++c)
      p.has_values = p.has_values || !f[c].empty();
    points.push_back(std::move(p));
  }
  return points;
}

HistoryPoint history_point(const tuning::EvaluationRecord& record) {
  HistoryPoint p;
  p.controller = record.controller;
  p.evaluation = record.index;
  p.stage = record.stage;
  p.algorithm = record.algorithm;
  p.cost = record.evaluation ? record.evaluation->cost : std::numeric_limits<double>::quiet_NaN();
  p.ok = record.evaluation && record.evaluation->ok();
  p.has_values = record.values.size() > 0;
  return p;
}

}  // namespace formtune
