#include "formtune/tuning/gains/sweep.hpp"

#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <exception>
#include <mutex>
#include <thread>

#include "formtune/models/errors.hpp"
#include "formtune/tuning/gains/cost.hpp"
#include "formtune/tuning/gains/distributed.hpp"

namespace formtune::tuning {

std::string SweepProblem::parameter_name() const {
  return parameter == SweepParameter::kDisturbanceFactor ? "disturbance_factor" : "sample";
}

std::vector<double> linear_grid(double from, double to, int n) {
  std::vector<double> v;
  if (n <= 1) return {from};
  for (int i = 0; i < n; ++i)
    v.push_back(i + 1 == n ? to : from + (to - from) * static_cast<double>(i) / (n - 1));
  return v;
}

std::vector<Phi> spread_plants(const Phi& nominal, double spread, int samples, std::uint64_t seed) {
  TuningProblem p;
  WeightedScenario ws;
  ws.scenario.robot.phi = nominal;
  p.scenarios.push_back(ws);
  RobustOptions r;
  r.samples = samples;
  r.phi_spread = spread;
  r.seed = seed;
  p.robust = r;
  return draw_plants(p).front();
}

SweepResult run_sweep(const SweepProblem& problem, const SweepOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const int n_points = static_cast<int>(problem.points.size());
  const int n_cells = static_cast<int>(problem.controllers.size()) * n_points;
  SweepResult result;
  result.cells.resize(static_cast<std::size_t>(n_cells));
  std::vector<int> todo;
  for (int i = 0; i < n_cells; ++i) {
    SweepCell& cell = result.cells[static_cast<std::size_t>(i)];
    cell.controller = i / n_points;
    cell.point = i % n_points;
    if (options.known && static_cast<int>(options.known->size()) > i && (*options.known)[i])
      cell = *(*options.known)[i];
    else
      todo.push_back(i);
  }
  int done = n_cells - static_cast<int>(todo.size());
  // Under MPI each rank simulates every N-th cell to do (distributed.hpp).
  const int ranks = distributed_ranks();
  const std::vector<int> all_todo = todo;
  if (ranks > 1) {
    todo.clear();
    for (std::size_t t = 0; t < all_todo.size(); ++t)
      if (static_cast<int>(t % static_cast<std::size_t>(ranks)) == distributed_rank())
        todo.push_back(all_todo[t]);
  }
  std::atomic<int> next{0};
  std::mutex mutex;
  std::exception_ptr error;
  auto work = [&]() {
    for (int t = next.fetch_add(1); t < static_cast<int>(todo.size()); t = next.fetch_add(1)) {
      try {
        SweepCell& cell = result.cells[static_cast<std::size_t>(todo[t])];
        const SweepController& c = problem.controllers[static_cast<std::size_t>(cell.controller)];
        const SweepPoint& p = problem.points[static_cast<std::size_t>(cell.point)];
        Scenario sc = problem.scenario;
        sc.controller.kind = c.kind;
        sc.controller.gains = c.gains;
        sc.robot.phi = p.phi;
        sc.disturbance = p.disturbance;
        SimulateOptions so;
        so.stop = options.stop;
        const SimulationResult r = simulate(sc, so);
        cell.status = r.status;
        cell.message = r.message;
        cell.metrics = r.metrics;
        cell.steps = r.steps;
        std::lock_guard<std::mutex> lock(mutex);
        if (r.status == SimulationStatus::kInterrupted) continue;
        ++done;
        if (options.on_cell) options.on_cell(cell, done, n_cells);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        next.store(static_cast<int>(todo.size()));
      }
    }
  };
  int n_threads = problem.threads > 0 ? problem.threads
                                      : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  n_threads = std::max(1, std::min(n_threads, static_cast<int>(todo.size())));
  std::vector<std::thread> workers;
  for (int t = 1; t < n_threads; ++t) workers.emplace_back(work);
  work();
  for (auto& w : workers) w.join();
  if (error) std::rethrow_exception(error);
  if (ranks > 1)
    exchange_sweep_cells(all_todo, result.cells, [&](const SweepCell& cell) {
      ++done;
      if (options.on_cell) options.on_cell(cell, done, n_cells);
    });
  for (const SweepCell& cell : result.cells) {
    if (cell.status == SimulationStatus::kInterrupted) result.interrupted = true;
    else if (cell.status != SimulationStatus::kOk) ++result.failed;
  }
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

namespace {

constexpr const char* kSweepFingerprintPrefix = "# formtune sweep history v1 fingerprint=";
constexpr const char* kSweepHeader = "controller,point,status,d1,d2,beta,xc,yc,theta,effort,steps,message";

std::string exact(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("nan");
}

bool read_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

template <typename Int>
bool read_int(const std::string& s, Int& out) {
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

bool split_fields(const std::string& line, std::vector<std::string>& fields) {
  fields.assign(1, std::string());
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted && ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"';
      ++i;
    } else if (ch == '"') {
      quoted = !quoted;
    } else if (ch == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += ch;
    }
  }
  return !quoted;
}

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string cell_row(const SweepCell& c) {
  std::ostringstream row;
  row << c.controller << ',' << c.point << ',' << status_name(c.status);
  for (int j = 0; j < 6; ++j) row << ',' << exact(c.metrics.ise(j));
  row << ',' << exact(c.metrics.effort) << ',' << c.steps << ',' << quoted(c.message);
  return row.str();
}

}  // namespace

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
  add(s.simulation.duration_s);
  add(s.simulation.sample_time_s ? *s.simulation.sample_time_s : -1.0);
  add(s.simulation.rtol);
  add(s.simulation.atol);
  for (const auto& c : p.controllers) {
    text += c.label + ";" + cascade_name(c.kind) + ";";
    const Gains& g = c.gains;
    for (const auto* v : {&g.k1, &g.lambda_pF, &g.lambda_iF, &g.delta_c, &g.boundary_F}) add_vec(*v);
    for (const auto* v : {&g.QD, &g.lambda_pV, &g.lambda_iV, &g.kV, &g.switch_width}) add_vec(*v);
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
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

SweepHistory load_sweep_history(const std::string& path, const SweepProblem& problem) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the sweep history to resume from");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  SweepHistory h;
  h.path = path;
  const int n_points = static_cast<int>(problem.points.size());
  const int n_controllers = static_cast<int>(problem.controllers.size());
  h.cells.resize(static_cast<std::size_t>(n_points * n_controllers));
  std::vector<std::string> lines;
  std::size_t start = 0;
  bool torn = false;
  while (start < text.size()) {
    const std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos) {
      torn = true;
      break;
    }
    lines.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  const std::string header = kSweepHeader;
  if (lines.empty()) {
    if (torn && header.rfind(text, 0) == 0) return h;
    throw InputError(path + ": not a formtune sweep history (expected the header '" + header + "')");
  }
  if (lines[0] != header)
    throw InputError(path + ":1: not a formtune sweep history (expected the header '" + header + "')");
  if (lines.size() < 2) return h;
  const std::string expected = kSweepFingerprintPrefix + sweep_fingerprint(problem);
  if (lines[1].rfind(kSweepFingerprintPrefix, 0) != 0)
    throw InputError(path + ":2: corrupt sweep history: expected the fingerprint line '" +
                     std::string(kSweepFingerprintPrefix) + "…'");
  if (lines[1] != expected)
    throw InputError(path + ":2: the history belongs to another sweep (fingerprint " +
                     lines[1].substr(std::string(kSweepFingerprintPrefix).size()) +
                     ", this sweep's is " + sweep_fingerprint(problem) + ")");
  std::vector<std::string> f;
  for (std::size_t i = 2; i < lines.size(); ++i) {
    const std::string where = path + ":" + std::to_string(i + 1) + ": corrupt sweep history: ";
    if (!split_fields(lines[i], f) || f.size() != 12)
      throw InputError(where + "expected 12 comma-separated fields");
    SweepCell c;
    if (!read_int(f[0], c.controller) || !read_int(f[1], c.point) || c.controller < 0 ||
        c.controller >= n_controllers || c.point < 0 || c.point >= n_points)
      throw InputError(where + "controller and point must be indices of this sweep");
    bool known = false;
    for (SimulationStatus st : {SimulationStatus::kOk, SimulationStatus::kDegenerateFormation,
                                SimulationStatus::kIntegratorFailure, SimulationStatus::kNonFinite})
      if (f[2] == status_name(st)) {
        c.status = st;
        known = true;
      }
    if (!known) throw InputError(where + "unknown status '" + f[2] + "'");
    for (int j = 0; j < 6; ++j) {
      double v = 0.0;
      if (!read_double(f[static_cast<std::size_t>(3 + j)], v))
        throw InputError(where + "ISE '" + f[static_cast<std::size_t>(3 + j)] + "' is not a number");
      c.metrics.ise(j) = v;
    }
    if (!read_double(f[9], c.metrics.effort) || !read_int(f[10], c.steps))
      throw InputError(where + "effort and steps must be numbers");
    c.message = f[11];
    auto& slot = h.cells[static_cast<std::size_t>(c.controller * n_points + c.point)];
    if (slot) throw InputError(where + "the same simulation appears twice");
    slot = c;
    ++h.rows;
  }
  return h;
}

SweepHistoryWriter::SweepHistoryWriter(const std::string& path, const SweepProblem& problem,
                                       const SweepHistory* resumed) {
  const std::string write_path = resumed ? path + ".resume.tmp" : path;
  out_.open(write_path);
  if (!out_) throw InputError(write_path + ": cannot write the sweep history");
  out_ << kSweepHeader << "\n" << kSweepFingerprintPrefix << sweep_fingerprint(problem) << "\n";
  if (resumed)
    for (const auto& c : resumed->cells)
      if (c) out_ << cell_row(*c) << "\n";
  out_.flush();
  if (resumed) {
    std::error_code ec;
    std::filesystem::rename(write_path, path, ec);
    if (ec) throw InputError(path + ": cannot replace the sweep history: " + ec.message());
  }
}

void SweepHistoryWriter::write(const SweepCell& cell) {
  out_ << cell_row(cell) << "\n";
  out_.flush();
}

}  // namespace formtune::tuning
