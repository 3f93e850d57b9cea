#include "formtune/tuning/gains/resume.hpp"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "formtune/models/errors.hpp"
#include "formtune/tuning/gains/cost.hpp"

namespace formtune::tuning {

namespace {

constexpr const char* kFingerprintPrefix = "# formtune tune history v1 fingerprint=";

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

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

void add_gains(Canon& c, const Gains& g) {
  c << g.k1 << g.lambda_pF << g.lambda_iF << g.delta_c << g.boundary_F << g.QD << g.lambda_pV
    << g.lambda_iV << g.kV << g.switch_width << static_cast<int>(g.switch_function);
}

/// Splits one CSV line; fields may be quoted ("" inside quotes is a quote).
bool split_csv(const std::string& line, std::vector<std::string>& fields) {
  fields.clear();
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        field += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      fields.push_back(field);
      field.clear();
    } else {
      field += ch;
    }
  }
  if (quoted) return false;
  fields.push_back(field);
  return true;
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

template <typename Int>
bool parse_int(const std::string& s, Int& out) {
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

std::string problem_fingerprint(const TuningProblem& p) {
  Canon c;
  c << "scenarios" << static_cast<int>(p.scenarios.size());
  for (const auto& ws : p.scenarios) {
    const Scenario& s = ws.scenario;
    c << ws.label << ws.weight << s.robot.a_m << s.robot.phi << s.robot.phi_model;
    if (s.robot.saturation) c << "saturated" << s.robot.saturation->u_max << s.robot.saturation->w_max;
    c << s.simulation.duration_s << (s.simulation.sample_time_s ? *s.simulation.sample_time_s : -1.0)
      << s.simulation.rtol << s.simulation.atol;
    if (s.disturbance) c << "disturbance" << s.disturbance->time_s << s.disturbance->factor;
    c << cascade_name(s.controller.kind);
    add_gains(c, s.controller.gains);
  }
  c << "cascades";
  for (CascadeKind k : p.cascades) c << cascade_name(k);
  c << "tune";
  for (const auto& g : p.tune)
    c << g.name << static_cast<int>(g.per_component) << static_cast<int>(g.scale) << g.lower << g.upper;
  c << "objective" << p.objective.weights << static_cast<int>(p.objective.aggregate) << p.objective.effort;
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
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a(c.text())));
  return buf;
}

std::string history_fingerprint_line(const TuningProblem& problem) {
  return kFingerprintPrefix + problem_fingerprint(problem);
}

const HistoryRow* ResumeHistory::find(int cascade, int index) const {
  if (cascade < 0 || cascade >= static_cast<int>(cascades.size())) return nullptr;
  const auto& rows = cascades[static_cast<std::size_t>(cascade)];
  if (index < 0 || index >= static_cast<int>(rows.size())) return nullptr;
  return &rows[static_cast<std::size_t>(index)];
}

ResumeHistory load_resume_history(const std::string& path, const TuningProblem& problem) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the history file to resume from");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();

  ResumeHistory h;
  h.path = path;
  for (const auto& g : problem.tune)
    for (const auto& col : value_names(g)) h.columns.push_back(col);
  h.cascades.resize(problem.cascades.size());

  // Complete lines only: a last line without its newline is torn.
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos) {
      h.torn_last_line = true;
      break;
    }
    lines.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  std::string header = "controller,evaluation,stage,algorithm";
  for (const auto& col : h.columns) header += "," + col;
  header += ",cost,ok,steps,seconds,failure";
  const std::string expected = history_fingerprint_line(problem);
  if (lines.empty()) {
    if (h.torn_last_line && header.rfind(text, 0) == 0) return h;  // killed while starting
    throw InputError(path + ": not a formtune tuning history (expected the header '" + header + "')");
  }
  if (lines[0] != header) {
    if (lines[0].rfind("controller,evaluation,stage,algorithm,", 0) == 0)
      throw InputError(path + ":1: the history belongs to another tuning problem (its columns are '" +
                       lines[0] + "', this problem's '" + header + "')");
    throw InputError(path + ":1: not a formtune tuning history (expected the header '" + header + "')");
  }
  if (lines.size() < 2) return h;  // killed before the fingerprint was written
  if (lines[1].rfind(kFingerprintPrefix, 0) != 0)
    throw InputError(path + ":2: corrupt history: expected the fingerprint line '" +
                     std::string(kFingerprintPrefix) + "…'");
  if (lines[1] != expected)
    throw InputError(path + ":2: the history belongs to another tuning problem (fingerprint " +
                     lines[1].substr(std::string(kFingerprintPrefix).size()) + ", this problem's is " +
                     problem_fingerprint(problem) + ")");

  const std::size_t n_fields = 4 + h.columns.size() + 5;
  std::vector<std::string> f;
  int cascade = 0;
  for (std::size_t i = 2; i < lines.size(); ++i) {
    const int line_no = static_cast<int>(i) + 1;
    auto corrupt = [&](const std::string& why) {
      return InputError(path + ":" + std::to_string(line_no) + ": corrupt history: " + why);
    };
    if (!split_csv(lines[i], f) || f.size() != n_fields)
      throw corrupt("expected " + std::to_string(n_fields) + " comma-separated fields");
    HistoryRow row;
    row.line = line_no;
    row.controller = f[0];
    if (!parse_int(f[1], row.index) || !parse_int(f[2], row.stage))
      throw corrupt("evaluation and stage must be integers");
    row.algorithm = f[3];
    for (std::size_t k = 0; k < h.columns.size(); ++k) {
      const std::string& v = f[4 + k];
      if (v.empty()) {
        row.columns.emplace_back();
        continue;
      }
      double x = 0.0;
      if (!parse_double(v, x)) throw corrupt("column " + h.columns[k] + ": '" + v + "' is not a number");
      row.columns.emplace_back(x);
    }
    const std::size_t b = 4 + h.columns.size();
    if (!parse_double(f[b], row.cost)) throw corrupt("cost: '" + f[b] + "' is not a number");
    if (f[b + 1] != "0" && f[b + 1] != "1") throw corrupt("ok must be 0 or 1");
    row.ok = f[b + 1] == "1";
    if (!parse_int(f[b + 2], row.steps)) throw corrupt("steps must be an integer");
    if (!parse_double(f[b + 3], row.seconds)) row.seconds = 0.0;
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

HistoryFile::HistoryFile(const std::string& path, bool resuming)
    : path_(path), write_path_(resuming ? path + ".resume.tmp" : path), pending_(resuming),
      out_(write_path_) {
  if (!out_) throw InputError(write_path_ + ": cannot write the history file");
}

HistoryFile::~HistoryFile() {
  if (pending_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(write_path_, ec);
  }
}

void HistoryFile::write_fingerprint(const TuningProblem& problem) {
  out_ << history_fingerprint_line(problem) << "\n";
  out_.flush();
}

void HistoryFile::commit() {
  if (!pending_) return;
  out_.flush();
  std::error_code ec;
  std::filesystem::rename(write_path_, path_, ec);
  if (ec) throw InputError(path_ + ": cannot replace the history file: " + ec.message());
  pending_ = false;
}

}  // namespace formtune::tuning
