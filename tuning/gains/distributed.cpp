#include "formtune/tuning/gains/distributed.hpp"

#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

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
  int n = 1;  // the switching function
  for (const GainInfo& info : kGainInfo) n += info.size;
  return n;
}();
constexpr int kJobDoubles = 12;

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

/// What a worker rank sends back: its results as doubles, then its messages
/// (failure texts, concatenated) as characters.
struct RankReply {
  std::vector<double> numbers;
  std::string messages;
};

RankReply receive_reply(int rank, std::size_t n_doubles) {
  RankReply reply;
  reply.numbers.resize(n_doubles);
  check(MPI_Recv(reply.numbers.data(), static_cast<int>(n_doubles), MPI_DOUBLE, rank, kTagResults,
                 MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Recv");
  MPI_Status status;
  check(MPI_Probe(rank, kTagMessages, MPI_COMM_WORLD, &status), "MPI_Probe");
  int count = 0;
  MPI_Get_count(&status, MPI_CHAR, &count);
  reply.messages.assign(static_cast<std::size_t>(count), '\0');
  check(MPI_Recv(reply.messages.data(), count, MPI_CHAR, rank, kTagMessages, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE),
        "MPI_Recv");
  return reply;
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
  constexpr int kCellDoubles = 9;
  auto share = [&](int r) {
    std::vector<int> mine;
    for (std::size_t t = 0; t < todo.size(); ++t)
      if (static_cast<int>(t % static_cast<std::size_t>(g_ranks)) == r) mine.push_back(todo[t]);
    return mine;
  };
  if (g_rank != 0) {
    std::vector<double> numbers;
    std::string messages;
    for (int i : share(g_rank)) {
      const SweepCell& c = cells[static_cast<std::size_t>(i)];
      numbers.push_back(static_cast<double>(static_cast<int>(c.status)));
      numbers.push_back(static_cast<double>(c.steps));
      for (int j = 0; j < 6; ++j) numbers.push_back(c.metrics.ise(j));
      numbers.push_back(c.metrics.effort);
      messages += c.message;
      messages += '\0';
    }
    check(MPI_Send(numbers.data(), static_cast<int>(numbers.size()), MPI_DOUBLE, 0, kTagResults,
                   MPI_COMM_WORLD),
          "MPI_Send");
    check(MPI_Send(messages.data(), static_cast<int>(messages.size()), MPI_CHAR, 0, kTagMessages,
                   MPI_COMM_WORLD),
          "MPI_Send");
    return;
  }
  for (int r = 1; r < g_ranks; ++r) {
    const std::vector<int> mine = share(r);
    const RankReply reply = receive_reply(r, mine.size() * kCellDoubles);
    const std::vector<double>& numbers = reply.numbers;
    const std::string& messages = reply.messages;
    std::size_t at = 0;
    for (std::size_t k = 0; k < mine.size(); ++k) {
      const double* d = numbers.data() + k * kCellDoubles;
      SweepCell& c = cells[static_cast<std::size_t>(mine[k])];
      c.status = static_cast<SimulationStatus>(static_cast<int>(d[0]));
      c.steps = static_cast<long>(d[1]);
      for (int j = 0; j < 6; ++j) c.metrics.ise(j) = d[2 + j];
      c.metrics.effort = d[8];
      const std::size_t end = messages.find('\0', at);
      c.message = messages.substr(at, end == std::string::npos ? std::string::npos : end - at);
      at = end == std::string::npos ? messages.size() : end + 1;
      if (c.status != SimulationStatus::kInterrupted && received) received(c);
    }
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

#ifdef FORMTUNE_WITH_MPI
namespace {

void pack_results(const std::vector<int>& jobs, const std::vector<JobResult>& results,
                  std::vector<double>& numbers, std::string& messages) {
  for (int j : jobs) {
    const JobResult& r = results[static_cast<std::size_t>(j)];
    numbers.push_back(static_cast<double>(r.steps));
    numbers.push_back(r.seconds);
    numbers.push_back(static_cast<double>(static_cast<int>(r.status)));
    numbers.push_back(r.failure_time_s);
    numbers.push_back(r.duration_s);
    for (int i = 0; i < 6; ++i) numbers.push_back(r.metrics.ise(i));
    numbers.push_back(r.metrics.effort);
    messages += r.message;
    messages += '\0';
  }
}

}  // namespace
#endif

void gather_results(const CostFunction& cost, std::vector<JobResult>& results) {
#ifdef FORMTUNE_WITH_MPI
  for (int r = 1; r < g_ranks; ++r) {
    const std::vector<int> jobs = cost.jobs_of_rank(r, g_ranks);
    const RankReply reply = receive_reply(r, jobs.size() * kJobDoubles);
    const std::vector<double>& numbers = reply.numbers;
    const std::string& messages = reply.messages;
    std::size_t at = 0;
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      const double* d = numbers.data() + k * kJobDoubles;
      JobResult& out = results[static_cast<std::size_t>(jobs[k])];
      out.steps = static_cast<long>(d[0]);
      out.seconds = d[1];
      out.status = static_cast<SimulationStatus>(static_cast<int>(d[2]));
      out.failure_time_s = d[3];
      out.duration_s = d[4];
      for (int i = 0; i < 6; ++i) out.metrics.ise(i) = d[5 + i];
      out.metrics.effort = d[11];
      const std::size_t end = messages.find('\0', at);
      out.message = messages.substr(at, end == std::string::npos ? std::string::npos : end - at);
      at = end == std::string::npos ? messages.size() : end + 1;
    }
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
    std::vector<double> numbers;
    std::string messages;
    pack_results(jobs, results, numbers, messages);
    check(MPI_Send(numbers.data(), static_cast<int>(numbers.size()), MPI_DOUBLE, 0, kTagResults,
                   MPI_COMM_WORLD),
          "MPI_Send");
    check(MPI_Send(messages.data(), static_cast<int>(messages.size()), MPI_CHAR, 0, kTagMessages,
                   MPI_COMM_WORLD),
          "MPI_Send");
  }
#else
  (void)problem;
#endif
}

}  // namespace formtune::tuning
