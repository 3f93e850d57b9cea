#include "formtune/tuning/gains/distributed.hpp"

#include <concepts>
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "formtune/models/errors.hpp"

#ifdef FORMTUNE_WITH_MPI
#include <mpi.h>
#endif

namespace formtune::tuning {

namespace {
int g_ranks = 1;  // ranks of the active session (1: none)
}  // namespace

#ifdef FORMTUNE_WITH_MPI
namespace {

int g_rank = 0;

constexpr int kTagCommand = 71;
constexpr int kTagResults = 72;
constexpr int kTagMessages = 73;
constexpr int kGainDoubles = [] {
  int n = 1;                                                             // the switching function
  for (const GainInfo& info : kGainInfo) n += info.size_for(kTriangle);  // tuning: the triangle
  return n;
}();

/// Whether an MPI launcher started this process with more than one rank.
bool launched_with_ranks() {
  for (const char* v :
       {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_STEP_NUM_TASKS", "MPI_LOCALNRANKS"})
    if (const char* s = std::getenv(v); s && std::atoi(s) > 1) return true;
  return false;
}

void pack_gains(const Gains& g, std::vector<double>& out) {
  for_each_gain(g, [&](const GainInfo&, const auto& member) {
    for (int i = 0; i < member.size(); ++i) out.push_back(member(i));
  });
  out.push_back(static_cast<double>(static_cast<int>(g.switch_function)));
}

Gains unpack_gains(const double* d) {
  Gains g;
  for_each_gain(g, [&](const GainInfo&, auto& member) {
    for (int i = 0; i < member.size(); ++i) member(i) = *d++;
  });
  g.switch_function = static_cast<SwitchFunction>(static_cast<int>(*d));
  return g;
}

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw RunFailure(std::string("MPI: ") + what + " failed");
}

// What a worker rank sends back, one wire format for every kind of record
// (a sweep cell, a tuning simulation): the records' numeric fields as
// doubles, in the order their wire_fields list gives (one list for the
// packing and the unpacking), then their messages (failure texts) as
// characters, each ended by a NUL.

/// Appends a field to the doubles of a message.
struct PackField {
  std::vector<double>& out;
  void operator()(double v) const { out.push_back(v); }
  void operator()(long v) const { out.push_back(static_cast<double>(v)); }
  void operator()(SimulationStatus v) const {
    out.push_back(static_cast<double>(static_cast<int>(v)));
  }
  // Per-variable metrics: the triangle's six (tuning and sweeps run the
  // triangle's variables; TuningProblem::validate refuses a virtual structure).
  void operator()(const Eigen::VectorXd& v) const {
    for (int i = 0; i < kTriangle; ++i) out.push_back(v(i));
  }
};

/// Reads a field back from the doubles of a message, in the same order.
struct UnpackField {
  const double*& in;
  void operator()(double& v) const { v = *in++; }
  void operator()(long& v) const { v = static_cast<long>(*in++); }
  void operator()(SimulationStatus& v) const {
    v = static_cast<SimulationStatus>(static_cast<int>(*in++));
  }
  void operator()(Eigen::VectorXd& v) const {
    v.resize(kTriangle);
    for (int i = 0; i < kTriangle; ++i) v(i) = *in++;
  }
};

/// The numeric fields of a sweep cell on the wire (const or not).
template <class Cell, class Visit>
requires std::same_as<std::remove_const_t<Cell>, SweepCell>
void wire_fields(Cell& c, Visit&& visit) {
  visit(c.status);
  visit(c.steps);
  visit(c.metrics.ise);
  visit(c.metrics.effort);
}

/// The numeric fields of one tuning simulation on the wire (const or not).
template <class Result, class Visit>
requires std::same_as<std::remove_const_t<Result>, JobResult>
void wire_fields(Result& r, Visit&& visit) {
  visit(r.steps);
  visit(r.seconds);
  visit(r.status);
  visit(r.failure_time_s);
  visit(r.duration_s);
  visit(r.metrics.ise);
  visit(r.metrics.effort);
}

/// How many doubles a record of type Record takes on the wire.
template <class Record>
std::size_t wire_doubles() {
  Record record;
  std::vector<double> numbers;
  wire_fields(record, PackField{numbers});
  return numbers.size();
}

/// A worker's reply to rank 0: `records` in order, packed by wire_fields.
template <class Record>
void send_reply(const std::vector<const Record*>& records) {
  std::vector<double> numbers;
  std::string messages;
  for (const Record* r : records) {
    wire_fields(*r, PackField{numbers});
    messages += r->message;
    messages += '\0';
  }
  check(MPI_Send(numbers.data(), static_cast<int>(numbers.size()), MPI_DOUBLE, 0, kTagResults,
                 MPI_COMM_WORLD),
        "MPI_Send");
  check(MPI_Send(messages.data(), static_cast<int>(messages.size()), MPI_CHAR, 0, kTagMessages,
                 MPI_COMM_WORLD),
        "MPI_Send");
}

/// Rank `rank`'s reply to send_reply, unpacked into `records` (as many as it sent).
template <class Record>
void receive_reply(int rank, const std::vector<Record*>& records) {
  const std::size_t per_record = wire_doubles<Record>();
  std::vector<double> numbers(records.size() * per_record);
  check(MPI_Recv(numbers.data(), static_cast<int>(numbers.size()), MPI_DOUBLE, rank, kTagResults,
                 MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Recv");
  MPI_Status status;
  check(MPI_Probe(rank, kTagMessages, MPI_COMM_WORLD, &status), "MPI_Probe");
  int count = 0;
  MPI_Get_count(&status, MPI_CHAR, &count);
  std::string messages(static_cast<std::size_t>(count), '\0');
  check(MPI_Recv(messages.data(), count, MPI_CHAR, rank, kTagMessages, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE),
        "MPI_Recv");
  const double* in = numbers.data();
  std::size_t at = 0;
  for (Record* r : records) {
    wire_fields(*r, UnpackField{in});
    const std::size_t end = messages.find('\0', at);
    r->message = messages.substr(at, end == std::string::npos ? std::string::npos : end - at);
    at = end == std::string::npos ? messages.size() : end + 1;
  }
}

}  // namespace
#endif

int distributed_ranks() { return g_ranks; }

int distributed_rank() {
#ifdef FORMTUNE_WITH_MPI
  return g_rank;
#else
  return 0;
#endif
}

void exchange_sweep_cells(const std::vector<int>& todo, std::vector<SweepCell>& cells,
                          const std::function<void(const SweepCell&)>& received) {
#ifdef FORMTUNE_WITH_MPI
  auto share = [&](int r) {
    std::vector<int> mine;
    for (std::size_t t = 0; t < todo.size(); ++t)
      if (static_cast<int>(t % static_cast<std::size_t>(g_ranks)) == r) mine.push_back(todo[t]);
    return mine;
  };
  if (g_rank != 0) {
    std::vector<const SweepCell*> mine;
    for (int i : share(g_rank)) mine.push_back(&cells[static_cast<std::size_t>(i)]);
    send_reply(mine);
    return;
  }
  for (int r = 1; r < g_ranks; ++r) {
    std::vector<SweepCell*> theirs;
    for (int i : share(r)) theirs.push_back(&cells[static_cast<std::size_t>(i)]);
    receive_reply(r, theirs);
    for (const SweepCell* c : theirs)
      if (c->status != SimulationStatus::kInterrupted && received) received(*c);
  }
#else
  (void)todo;
  (void)cells;
  (void)received;
#endif
}

bool DistributedSession::built_with_mpi() {
#ifdef FORMTUNE_WITH_MPI
  return true;
#else
  return false;
#endif
}

DistributedSession::DistributedSession() {
#ifdef FORMTUNE_WITH_MPI
  if (!launched_with_ranks()) return;
  int provided = 0;
  check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  initialized_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  g_rank = rank_;
  g_ranks = size_;
#endif
}

DistributedSession::~DistributedSession() {
#ifdef FORMTUNE_WITH_MPI
  if (!initialized_) return;
  if (rank_ == 0) {
    const double quit = 0.0;
    for (int r = 1; r < size_; ++r) MPI_Send(&quit, 1, MPI_DOUBLE, r, kTagCommand, MPI_COMM_WORLD);
  }
  g_ranks = 1;
  g_rank = 0;
  MPI_Finalize();
#endif
}

void send_evaluation(CascadeKind kind, long step_limit, const std::vector<Gains>& gains) {
#ifdef FORMTUNE_WITH_MPI
  std::vector<double> msg = {1.0, static_cast<double>(static_cast<int>(kind.outer)),
                             static_cast<double>(static_cast<int>(kind.inner)),
                             static_cast<double>(step_limit), static_cast<double>(gains.size())};
  for (const Gains& g : gains) pack_gains(g, msg);
  for (int r = 1; r < g_ranks; ++r)
    check(MPI_Send(msg.data(), static_cast<int>(msg.size()), MPI_DOUBLE, r, kTagCommand,
                   MPI_COMM_WORLD),
          "MPI_Send");
#else
  (void)kind;
  (void)step_limit;
  (void)gains;
#endif
}

void gather_results(const CostFunction& cost, std::vector<JobResult>& results) {
#ifdef FORMTUNE_WITH_MPI
  for (int r = 1; r < g_ranks; ++r) {
    std::vector<JobResult*> theirs;
    for (int j : cost.jobs_of_rank(r, g_ranks))
      theirs.push_back(&results[static_cast<std::size_t>(j)]);
    receive_reply(r, theirs);
  }
#else
  (void)cost;
  (void)results;
#endif
}

void serve_evaluations(const TuningProblem& problem) {
#ifdef FORMTUNE_WITH_MPI
  std::map<std::pair<int, int>, std::unique_ptr<CostFunction>> costs;
  for (;;) {
    MPI_Status status;
    check(MPI_Probe(0, kTagCommand, MPI_COMM_WORLD, &status), "MPI_Probe");
    int count = 0;
    MPI_Get_count(&status, MPI_DOUBLE, &count);
    std::vector<double> msg(static_cast<std::size_t>(count));
    check(
        MPI_Recv(msg.data(), count, MPI_DOUBLE, 0, kTagCommand, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Recv");
    if (msg.empty() || msg[0] == 0.0) return;
    CascadeKind kind;
    kind.outer = static_cast<OuterLaw>(static_cast<int>(msg[1]));
    kind.inner = static_cast<InnerLaw>(static_cast<int>(msg[2]));
    const long step_limit = static_cast<long>(msg[3]);
    const int n_scenarios = static_cast<int>(msg[4]);
    std::vector<Gains> gains;
    for (int s = 0; s < n_scenarios; ++s)
      gains.push_back(unpack_gains(msg.data() + 5 + s * kGainDoubles));
    auto& cost = costs[{static_cast<int>(kind.outer), static_cast<int>(kind.inner)}];
    if (!cost) cost = std::make_unique<CostFunction>(problem, kind);
    cost->set_step_limit(step_limit);
    std::vector<JobResult> results(static_cast<std::size_t>(cost->simulations_per_evaluation()));
    const std::vector<int> jobs = cost->jobs_of_rank(g_rank, g_ranks);
    cost->run_jobs(gains, jobs, nullptr, results);
    std::vector<const JobResult*> mine;
    for (int j : jobs) mine.push_back(&results[static_cast<std::size_t>(j)]);
    send_reply(mine);
  }
#else
  (void)problem;
#endif
}

}  // namespace formtune::tuning
