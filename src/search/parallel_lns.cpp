// The parallel large-neighbourhood search: worker processes (CBC is not safe in threads) each
// take a neighbourhood of the one incumbent this process keeps, solve its sub-MILP and
// insertion steps as the sequential search would (lnsStep), and send back what they found.
// A worker that dies costs its neighbourhood and is started anew.
#include <linux/sockios.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <thread>

#include "headstart/core/bytes.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/parallel.hpp"
#include "headstart/io/instance_json.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/world/instance.hpp"
#include "lns_step.hpp"

namespace headstart {
namespace detail {

namespace {

// A neighbourhood handed to a worker: the incumbent it starts from, the neighbourhood, the
// adaptive sizes now, its own seed and the search's time left.
struct Job {
  long long session = 0;
  long long iteration = 0;
  int hood = 0;
  std::uint64_t seed = 0;
  double secondsLeft = 0.0;
  bool stream = false;  // send improvements as they come, take newer incumbents mid-job
  std::vector<double> difficulty;
  std::vector<ScheduledTask> base;
};

// Message kinds: to a worker a job ('J') or a newer incumbent ('U'); from a worker, after
// its job's session, an improvement found mid-job ('I') or its answer ('A').
constexpr char kJobMessage = 'J', kUpdateMessage = 'U', kImprovement = 'I', kFinalAnswer = 'A';

// A worker's answer: whether the sub-MILP was solved to optimality, its insertion steps, and
// its best schedule when that differs from the base (with the neighbourhood that last
// improved its makespan).
struct Answer {
  long long session = 0;
  int hood = 0;
  bool solved = false;
  long long insertionSteps = 0;
  int credit = -1;
  bool changed = false;
  std::vector<ScheduledTask> schedule;
};

std::string encode(const Job& j) {
  ByteWriter w;
  w.put(kJobMessage);
  w.put(j.session);
  w.put(j.iteration);
  w.put(j.hood);
  w.put(j.seed);
  w.put(j.secondsLeft);
  w.put(j.stream);
  w.put(j.difficulty);
  w.put(j.base);
  return w.bytes;
}

Job decodeJob(const std::string& bytes) {
  ByteReader r(bytes);
  Job j;
  char kind = 0;
  r.get(kind);
  if (kind != kJobMessage) throw std::runtime_error("not an LNS job");
  r.get(j.session);
  r.get(j.iteration);
  r.get(j.hood);
  r.get(j.seed);
  r.get(j.secondsLeft);
  r.get(j.stream);
  r.get(j.difficulty);
  r.get(j.base);
  return j;
}

std::string encode(const Answer& a) {
  ByteWriter w;
  w.put(a.session);
  w.put(kFinalAnswer);
  w.put(a.hood);
  w.put(a.solved);
  w.put(a.insertionSteps);
  w.put(a.credit);
  w.put(a.changed);
  w.put(a.schedule);
  return w.bytes;
}

Answer decodeAnswer(const std::string& bytes) {
  ByteReader r(bytes);
  Answer a;
  char kind = 0;
  r.get(a.session);
  r.get(kind);
  if (kind != kFinalAnswer) throw std::runtime_error("not an LNS answer");
  r.get(a.hood);
  r.get(a.solved);
  r.get(a.insertionSteps);
  r.get(a.credit);
  r.get(a.changed);
  r.get(a.schedule);
  return a;
}

// An improvement a worker found mid-job: its session, the neighbourhood, the schedule.
std::string encodeImprovement(long long session, int hood, const Schedule& s) {
  ByteWriter w;
  w.put(session);
  w.put(kImprovement);
  w.put(hood);
  w.put(s.tasks);
  return w.bytes;
}

// The incumbent, for a worker still at work on an older one.
std::string encodeUpdate(const Schedule& s) {
  ByteWriter w;
  w.put(kUpdateMessage);
  w.put(s.tasks);
  return w.bytes;
}

// The kind of a message from a worker (after its session), or 0.
char answerKind(const std::string& bytes) {
  return bytes.size() > sizeof(long long) ? bytes[sizeof(long long)] : '\0';
}

// A newer incumbent to a worker at work, unless its stream is backed up (it then gets the
// incumbent with its next job).
void sendUpdateUnlessBackedUp(int fd, const std::string& update) {
  int queued = 0;
  if (::ioctl(fd, SIOCOUTQ, &queued) == 0 && queued + static_cast<int>(update.size()) > (64 << 10))
    return;
  (void)sendMessage(fd, update);
}

// Messages between rank 0 and the other ranks (MPI tags).
enum Tag : int {
  kSession = 7101,
  kJob = 7102,
  kAnswer = 7103,
  kQuit = 7104,
  kLost = 7105,
  kStop = 7106,
  kImprove = 7107,  // an improvement a rank's worker found mid-job
  kUpdate = 7108    // a newer incumbent, for a rank still at work on an older one
};
// A rank that takes no message within this long, or does not answer this long after it was
// told to stop (kStop, when the search ends), is taken for dead (under `mpirun
// --enable-recovery` a rank's death does not end the job, and MPI says nothing of it): it
// costs its neighbourhood, not the run. A living rank takes a message at once (it waits for
// one whenever it has no job) and answers a stop within milliseconds (it looks for one every
// 5 ms while its worker works).
constexpr double kRankSilenceSeconds = 3.0;
// After a search that ran to its time limit, a stopped rank is waited for only as long as the
// limit's grace has left (at least this long), so that a dead rank does not take the run past
// its budget; a living one answers within milliseconds.
constexpr double kRankStopSeconds = 0.5;
// A rank at work takes a newer incumbent within milliseconds (it looks for messages every
// 5 ms); one that has not within this long is sent no more in its job.
constexpr double kRankUpdateSeconds = 0.25;
// kQuit's words when a rank was taken for dead: the others then end without MPI_Finalize.
constexpr const char* kQuitRankLost = "rank-lost";

// What a rank needs to do rank 0's jobs: the instance and the search's settings (the learned
// neighbourhood stays on rank 0: it is a function, not data).
std::string encodeSession(long long session, const Instance& inst, const LnsOptions& o) {
  ByteWriter w;
  w.put(session);
  w.put(instanceToJson(inst).dump());
  w.put(o.sub);
  w.put(o.minFreed);
  w.put(o.maxFreed);
  w.put(o.initialDifficulty);
  w.put(o.insertionsPerMilp);
  w.put(o.neighbourhoods.size());
  for (const auto& n : o.neighbourhoods) w.put(n);
  return w.bytes;
}

struct RankSession {
  long long session = 0;
  std::optional<Instance> instance;
  LnsOptions options;
};

void decodeSession(const std::string& bytes, RankSession& s) {
  ByteReader r(bytes);
  std::string text;
  r.get(s.session);
  r.get(text);
  s.instance.emplace(instanceFromJson(nlohmann::json::parse(text), "rank 0's instance"));
  s.options = LnsOptions{};
  r.get(s.options.sub);
  r.get(s.options.minFreed);
  r.get(s.options.maxFreed);
  r.get(s.options.initialDifficulty);
  r.get(s.options.insertionsPerMilp);
  std::size_t n = 0;
  r.get(n);
  s.options.neighbourhoods.resize(n);
  for (auto& name : s.options.neighbourhoods) r.get(name);
}

// One job, as a worker does it: lnsStep on its own copy of the incumbent. With job.stream
// (and `fd`), each better schedule goes to the incumbent's keeper at once, and a newer
// incumbent from it replaces the copy between steps when it is better.
Answer answer(const LnsSettings& settings, std::vector<LnsHood>& hoods, const Job& job,
              int fd = -1) {
  const Instance& inst = settings.instance;
  if (job.hood < 0 || job.hood >= static_cast<int>(hoods.size()) ||
      job.difficulty.size() != hoods.size() || static_cast<int>(job.base.size()) != inst.numTasks())
    throw std::runtime_error("a malformed LNS job");
  for (std::size_t i = 0; i < hoods.size(); ++i) hoods[i].stats.difficulty = job.difficulty[i];
  const auto t0 = LnsClock::now();
  const Schedule base{job.base};
  LnsIncumbent local(base);
  Rng rng(job.seed);
  Answer a;
  a.session = job.session;
  a.hood = job.hood;
  const bool stream = job.stream && fd >= 0;
  const LnsOffer offer = [&](const Schedule& candidate, int hood) {
    if (local.offer(inst, candidate) != LnsIncumbent::Verdict::Better) return false;
    a.credit = hood;
    if (stream) (void)sendMessage(fd, encodeImprovement(job.session, hood, local.schedule));
    return false;
  };
  const std::function<double()> secondsLeft = [&] { return job.secondsLeft - secondsSince(t0); };
  std::function<void()> between;
  if (stream)
    between = [&] {
      pollfd p{fd, POLLIN, 0};
      std::string message;
      while (::poll(&p, 1, 0) > 0 && (p.revents & POLLIN) && receiveMessage(fd, message)) {
        ByteReader r(message);
        char kind = 0;
        r.get(kind);
        if (kind != kUpdateMessage) continue;
        Schedule newer;
        r.get(newer.tasks);
        if (static_cast<int>(newer.tasks.size()) != inst.numTasks()) continue;
        const LnsIncumbent n(newer);  // validated by the keeper
        if (n.makespan < local.makespan - 1e-9 ||
            (n.makespan <= local.makespan + 1e-9 && n.total < local.total - 1e-9))
          local = n;
      }
    };
  const LnsStepOutcome step = lnsStep(settings, hoods, job.hood, local.schedule, rng, secondsLeft,
                                      offer, job.iteration, between);
  a.solved = step.solved;
  a.insertionSteps = step.insertionSteps;
  a.changed = !(local.schedule == base);
  if (a.changed) a.schedule = local.schedule.tasks;
  return a;
}

// A worker process's life: answers the jobs that arrive on `fd` until the stream ends (an
// incumbent that arrives between jobs is dropped: the next job carries the newest).
[[noreturn]] void serve(int fd, const LnsSettings& settings, std::vector<LnsHood> hoods) {
  std::string message;
  int rc = 0;
  try {
    while (receiveMessage(fd, message)) {
      if (message.empty() || message[0] != kJobMessage) continue;
      if (!sendMessage(fd, encode(answer(settings, hoods, decodeJob(message), fd)))) break;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "headstart: LNS worker: %s\n", e.what());
    rc = 2;
  }
  std::fflush(nullptr);
  ::_exit(rc);
}

struct Worker {
  int rank = 0;         // > 0: another MPI rank does its jobs
  bool gone = false;    // that rank cannot be reached
  bool updates = true;  // that rank takes newer incumbents (until one is not taken at once)
  pid_t pid = -1;
  int fd = -1;
  bool busy = false;
  double sentAt = 0.0;
  long long version = 0;  // of the incumbent its job started from
  int hood = 0;
  std::optional<Answer> answer;  // received, not yet merged (deterministic rounds)
  LnsWorkerStats stats;
};

class Pool {
 public:
  Pool(const LnsSettings& settings, const std::vector<LnsHood>& hoods, int n)
      : settings_(settings), hoods_(hoods), workers_(static_cast<std::size_t>(n)) {
    for (int i = 0; i < n; ++i) {
      workers_[i].stats.worker = i;
      if (!start(i)) {
        shutdown();
        throw std::runtime_error("improveByLns: cannot start an LNS worker process");
      }
    }
  }
  ~Pool() { shutdown(); }
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;

  std::vector<Worker>& workers() { return workers_; }

  // Starts (or restarts) worker i; false when fork or socketpair failed.
  bool start(int i) {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0) return false;
    std::fflush(nullptr);
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(sv[0]);
      ::close(sv[1]);
      return false;
    }
    if (pid == 0) {
      ::close(sv[0]);
      // The other workers' ends stay with the parent only: a copy here would keep their
      // streams open after the parent closes them.
      for (const Worker& w : workers_)
        if (w.fd >= 0) ::close(w.fd);
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(1);
      installWorkerInterruptHandlers();
      serve(sv[1], settings_, hoods_);
    }
    ::close(sv[1]);
    Worker& w = workers_[i];
    w.pid = pid;
    w.fd = sv[0];
    w.busy = false;
    w.answer.reset();
    if (settings_.options.onWorkerStart) settings_.options.onWorkerStart(i, pid);
    return true;
  }

  // Worker i is gone (its stream ended or broke): reaps it, counts its neighbourhood lost,
  // and starts it anew when `restart` (at most three times).
  void lost(int i, bool restart) {
    Worker& w = workers_[i];
    if (w.busy) ++w.stats.lost;
    spdlog::warn("LNS worker {}{} (process {}) ended{}", i,
                 parallelRank() > 0 ? fmt::format(" of rank {}", parallelRank()) : "", w.pid,
                 w.busy ? "; its neighbourhood is lost" : "");
    stop(w);
    if (restart && w.stats.restarts < 3 && start(i)) ++w.stats.restarts;
  }

  /// Ends worker i's job (it is killed) and starts it anew, quietly: the search that gave
  /// the job has ended (a rank's worker, told to stop).
  void cut(int i) {
    Worker& w = workers_[i];
    stop(w);
    (void)start(i);
  }

  /// Ends this process's workers (another rank's, a job of which may still be awaited, are
  /// left as they are).
  void shutdown() {
    for (Worker& w : workers_)
      if (w.rank == 0) stop(w);
  }

 private:
  static void stop(Worker& w) {
    if (w.fd >= 0) ::close(w.fd);  // an idle worker reads the end of its stream and exits
    w.fd = -1;
    if (w.pid > 0) {
      if (w.busy) ::kill(w.pid, SIGKILL);
      int status = 0;
      while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
      }
    }
    w.pid = -1;
    w.busy = false;
  }

  const LnsSettings& settings_;
  const std::vector<LnsHood>& hoods_;
  std::vector<Worker> workers_;
};

// A process bound to fewer cores than it has workers (mpirun binds each rank to one core by
// default) runs them on those cores only: says so, once.
void warnIfBound(int workers) {
  static bool warned = false;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (warned || ::sched_getaffinity(0, sizeof set, &set) != 0) return;
  const int allowed = CPU_COUNT(&set);
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  if (allowed >= std::min(workers, cores)) return;
  warned = true;
  spdlog::warn(
      "LNS: {} worker processes share the {} core(s) this process is bound to (of {}); under "
      "mpirun, `mpirun --bind-to none` lets them use the others",
      workers, allowed, cores);
}

}  // namespace

LnsResult improveByParallelLns(const Instance& inst, const Schedule& start,
                               const LnsOptions& options) {
  const auto t0 = LnsClock::now();
  LnsSearch search(inst, start, options);
  // (References, not a structured binding: clang 14 cannot capture those in lambdas.)
  std::vector<LnsHood>& hoods = search.hoods;
  const LnsSettings& settings = search.settings;
  LnsIncumbent& best = search.best;
  Rng& rng = search.rng;
  LnsResult& result = search.result;
  long long stall = 0, version = 0;
  // Answers still running at the time limit get this long before they are cut off.
  const double grace = std::clamp(0.02 * options.timeLimitSeconds, 0.05, 0.5);
  const auto elapsed = [&] { return secondsSince(t0); };
  warnIfBound(std::max(1, options.workers));
  Pool pool(settings, hoods, std::max(1, options.workers));
  auto& workers = pool.workers();
  // Under mpirun, the other ranks join as one worker each (serveLnsRanks).
  static long long sessions = 0;
  const long long session = ++sessions;
  if (options.acrossRanks && parallelRank() == 0 && parallelSize() > 1) {
    const std::string hello = encodeSession(session, inst, options);
    for (int rank = 1; rank < parallelSize(); ++rank)
      if (!parallelSend(rank, kSession, hello, kRankSilenceSeconds)) {
        spdlog::warn("LNS: rank {} takes no message; taken for dead", rank);
        markParallelRankLost();
      } else {
        Worker w;
        w.rank = rank;
        w.stats.worker = static_cast<int>(workers.size());
        w.stats.rank = rank;
        workers.push_back(std::move(w));
      }
  }
  result.workers = static_cast<int>(workers.size());
  result.deterministic = options.deterministic;
  // The learned neighbourhoods (the last ones) are functions on this rank: other ranks draw
  // from the built-in ones.
  const std::size_t sharedHoods =
      hoods.size() - (options.learned ? 1 : 0) - (options.selector ? 1 : 0);
  const auto alive = [](const Worker& w) { return w.rank > 0 ? !w.gone : w.fd >= 0; };
  const auto lose = [&](int i) {
    Worker& w = workers[i];
    if (w.rank == 0) return pool.lost(i, elapsed() < options.timeLimitSeconds);
    if (w.busy) ++w.stats.lost;
    w.busy = false;
    w.gone = true;  // a rank that cannot be reached gets no more neighbourhoods
    markParallelRankLost();
  };

  const auto dispatch = [&](int i) {
    Worker& w = workers[i];
    Job job;
    job.session = session;
    job.iteration = ++result.iterations;
    ++stall;
    job.hood = drawHood(hoods, w.rank > 0 ? sharedHoods : hoods.size(), rng);
    ++hoods[job.hood].stats.tries;
    job.seed = rng.next();
    job.secondsLeft = options.timeLimitSeconds - elapsed();
    // Asynchronous workers on this machine share the incumbent as it improves.
    job.stream = !options.deterministic;
    w.updates = true;
    for (const auto& h : hoods) job.difficulty.push_back(h.stats.difficulty);
    job.base = best.schedule.tasks;
    w.busy = true;
    w.sentAt = elapsed();
    w.version = version;
    w.hood = job.hood;
    const bool sent = w.rank > 0 ? parallelSend(w.rank, kJob, encode(job), kRankSilenceSeconds)
                                 : sendMessage(w.fd, encode(job));
    if (!sent) lose(i);
  };
  // A new incumbent goes to the workers still at work on an older one (not to one whose
  // stream is backed up: it gets the incumbent with its next job), other ranks' too (a rank
  // that does not take it within kRankUpdateSeconds gets no more in this job).
  const auto share = [&](const Worker* from) {
    if (options.deterministic) return;
    std::string update;
    for (Worker& w : workers) {
      if (&w == from || !w.busy) continue;
      if (w.rank > 0) {
        if (w.gone || !w.updates) continue;
        if (update.empty()) update = encodeUpdate(best.schedule);
        if (!parallelSend(w.rank, kUpdate, update, kRankUpdateSeconds)) w.updates = false;
        continue;
      }
      if (w.fd < 0) continue;
      if (update.empty()) update = encodeUpdate(best.schedule);
      sendUpdateUnlessBackedUp(w.fd, update);
    }
  };
  // The trajectory and the callback for a better incumbent; true when the search must stop.
  const auto improved = [&](Worker& w, int hood) {
    stall = 0;
    ++result.improvements;
    ++w.stats.improvements;
    ++hoods[hood].stats.improvements;
    result.trajectory.push_back({elapsed(), best.makespan, -kInf});
    share(&w);
    if (options.onBetterSchedule) options.onBetterSchedule(best.schedule);
    if (options.onIncumbent && !options.onIncumbent(elapsed(), best.makespan)) {
      result.stopReason = StopReason::Callback;
      return true;
    }
    return false;
  };
  // Merges one answer into the incumbent; true when the search must stop (the callback).
  const auto merge = [&](Worker& w, const Answer& a) {
    LnsHood& h = hoods[a.hood];
    if (a.solved) ++h.stats.solvedOptimal;
    h.stats.difficulty = nextDifficulty(h.stats.difficulty, a.solved);
    result.insertionSteps += a.insertionSteps;
    if (w.version != version) ++w.stats.stale;
    if (!a.changed) return false;
    const auto verdict = best.offer(inst, Schedule{a.schedule});
    if (verdict == LnsIncumbent::Verdict::Rejected) return false;
    ++version;
    if (verdict != LnsIncumbent::Verdict::Better) {
      share(&w);
      return false;
    }
    return improved(w, a.credit >= 0 ? a.credit : a.hood);
  };
  // An improvement a worker sent mid-job: offered at once; the worker stays at work.
  const auto midJob = [&](Worker& w, const std::string& message) {
    ByteReader r(message);
    long long of = 0;
    char kind = 0;
    int hood = 0;
    Schedule s;
    try {
      r.get(of);
      r.get(kind);
      r.get(hood);
      r.get(s.tasks);
    } catch (const std::exception&) {
      return false;
    }
    if (of != session || hood < 0 || hood >= static_cast<int>(hoods.size()) ||
        static_cast<int>(s.tasks.size()) != inst.numTasks())
      return false;
    const auto verdict = best.offer(inst, s);
    if (verdict == LnsIncumbent::Verdict::Rejected) return false;
    ++version;
    w.version = version;  // the worker is at work on this incumbent now
    if (verdict != LnsIncumbent::Verdict::Better) return false;
    return improved(w, hood);
  };
  // Worker i's answer as bytes (none: the worker is gone); in asynchronous mode merged at once.
  const auto accept = [&](int i, const std::string* message) {
    Worker& w = workers[i];
    std::optional<Answer> a;
    if (message) {
      try {
        a = decodeAnswer(*message);
        if (a->session != session || a->hood < 0 || a->hood >= static_cast<int>(hoods.size()) ||
            (a->changed && static_cast<int>(a->schedule.size()) != inst.numTasks()))
          a.reset();
      } catch (const std::exception&) {
        a.reset();
      }
    }
    if (!a) {
      lose(i);
      return false;
    }
    w.busy = false;
    ++w.stats.jobs;
    w.stats.busySeconds += elapsed() - w.sentAt;
    if (options.deterministic) {
      w.answer = std::move(a);
      return false;
    }
    return merge(w, *a);
  };
  const auto receiveLocal = [&](int i) {
    std::string message;
    const bool got = receiveMessage(workers[i].fd, message);
    if (got && answerKind(message) == kImprovement) return midJob(workers[i], message);
    return accept(i, got ? &message : nullptr);
  };
  // The answers other ranks have sent (of this search; an older one's are dropped).
  const auto receiveRanks = [&] {
    int source = 0, tag = 0;
    bool stop = false;
    while (parallelProbe(&source, &tag)) {
      const std::string message = parallelReceive(source, &source, &tag);
      if (tag != kAnswer && tag != kLost && tag != kImprove) continue;
      ByteReader peek(message);
      long long of = 0;
      peek.get(of);
      if (of != session) continue;
      for (int i = 0; i < static_cast<int>(workers.size()); ++i) {
        Worker& w = workers[i];
        if (w.rank != source || !w.busy) continue;
        if (tag == kImprove) {
          if (midJob(w, message)) stop = true;
        } else if (tag == kLost) {
          // Its worker process died: the neighbourhood is lost, the rank goes on.
          ++w.stats.lost;
          w.busy = false;
        } else if (accept(i, &message)) {
          stop = true;
        }
      }
    }
    return stop;
  };

  bool draining = false;  // no more neighbourhoods: the outstanding answers, then the end
  bool stop = false;
  double lastProgress = elapsed();
  while (!stop) {
    if (options.onProgress && elapsed() - lastProgress >= options.progressSeconds) {
      lastProgress = elapsed();
      options.onProgress(lastProgress, result.iterations, best.makespan);
    }
    const bool anyBusy =
        std::any_of(workers.begin(), workers.end(), [](const Worker& w) { return w.busy; });
    if (options.deterministic && !anyBusy) {
      // The round is complete: its answers in worker order.
      for (Worker& w : workers)
        if (w.answer) {
          const Answer a = std::move(*w.answer);
          w.answer.reset();
          if (!stop && merge(w, a)) stop = true;
        }
      if (stop) break;
    }
    if (!draining) {
      const StopReason why = lnsShouldStop(options, best.makespan, stall, result.iterations);
      if (why == StopReason::Target || why == StopReason::Interrupted) {
        result.stopReason = why;
        break;
      }
      if (why != StopReason::None) {
        result.stopReason = why;
        draining = true;
      } else if (elapsed() >= options.timeLimitSeconds) {
        draining = true;
      }
    }
    if (!draining && (!options.deterministic || !anyBusy)) {
      for (int i = 0; i < static_cast<int>(workers.size()); ++i) {
        if (workers[i].busy || !alive(workers[i])) continue;
        if (options.maxIterations > 0 && result.iterations >= options.maxIterations) break;
        dispatch(i);
      }
    }
    std::vector<pollfd> fds;
    std::vector<int> index;
    bool rankBusy = false;
    for (int i = 0; i < static_cast<int>(workers.size()); ++i) {
      if (!workers[i].busy) continue;
      if (workers[i].rank > 0) {
        rankBusy = true;
      } else if (workers[i].fd >= 0) {
        fds.push_back({workers[i].fd, POLLIN, 0});
        index.push_back(i);
      }
    }
    if (fds.empty() && !rankBusy) {
      if (draining || std::none_of(workers.begin(), workers.end(), alive)) break;
      continue;
    }
    const double cutoff = options.timeLimitSeconds + grace;
    if (elapsed() > cutoff) break;  // what is still running is cut off by the time limit
    // Other ranks' answers are looked for every few milliseconds, local ones as they come.
    double wait = std::min(rankBusy ? 0.005 : 0.2, cutoff - elapsed());
    if (options.onProgress)
      wait = std::min(wait, std::max(0.0, lastProgress + options.progressSeconds - elapsed()));
    const int ready = ::poll(fds.data(), fds.size(), static_cast<int>(wait * 1000.0) + 1);
    if (ready < 0 && errno != EINTR)
      throw std::runtime_error(fmt::format("improveByLns: poll failed: {}", errno));
    if (interruptRequested()) {
      result.stopReason = StopReason::Interrupted;
      break;
    }
    for (std::size_t k = 0; ready > 0 && k < fds.size() && !stop; ++k)
      if (fds[k].revents & (POLLIN | POLLHUP | POLLERR)) stop = receiveLocal(index[k]);
    if (rankBusy && !stop) stop = receiveRanks();
  }
  for (Worker& w : workers)
    if (w.busy) ++w.stats.cut;
  pool.shutdown();
  // Another rank still at work is told to stop; its answer is awaited (and dropped), so that
  // no message of this search is left for the next one (nor a send of it unmatched at the
  // end); a rank silent after that (kRankStopSeconds to kRankSilenceSeconds, by what the
  // budget has left) is taken for dead, its job lost.
  const auto takeForDead = [&](Worker& w) {
    --w.stats.cut;  // counted cut above; lost instead
    lose(static_cast<int>(&w - workers.data()));
  };
  ByteWriter stopWord;
  stopWord.put(session);
  for (Worker& w : workers)
    if (w.rank > 0 && w.busy && !w.gone &&
        !parallelSend(w.rank, kStop, stopWord.bytes, kRankSilenceSeconds))
      takeForDead(w);
  const double giveUp = elapsed() + std::clamp(options.timeLimitSeconds + grace - elapsed(),
                                               kRankStopSeconds, kRankSilenceSeconds);
  const auto awaited = [&] {
    return std::any_of(workers.begin(), workers.end(),
                       [](const Worker& w) { return w.rank > 0 && w.busy && !w.gone; });
  };
  while (awaited()) {
    int source = 0, tag = 0;
    if (!parallelProbe(&source, &tag)) {
      if (elapsed() <= giveUp) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        continue;
      }
      for (Worker& w : workers)
        if (w.rank > 0 && w.busy && !w.gone) {
          spdlog::warn(
              "LNS: rank {} did not answer by {:.1f} s; taken for dead, its "
              "neighbourhood lost",
              w.rank, elapsed());
          takeForDead(w);
        }
      break;
    }
    const std::string message = parallelReceive(source, &source, &tag);
    ByteReader peek(message);
    long long of = 0;
    peek.get(of);
    if ((tag != kAnswer && tag != kLost) || of != session) continue;
    for (Worker& w : workers)
      if (w.rank == source) w.busy = false;
  }
  const double seconds = elapsed();
  for (Worker& w : workers) {
    w.stats.idleSeconds = std::max(0.0, seconds - w.stats.busySeconds);
    result.workerStats.push_back(w.stats);
  }
  return search.finish(seconds);
}

}  // namespace detail

void serveLnsRanks() {
  using namespace detail;
  if (parallelRank() == 0 || parallelSize() < 2) return;
  // Each job runs in a worker process of this rank's own, as on rank 0: a solver that crashes
  // costs that job (rank 0 hears kLost), not the rank, whose death would end the MPI job.
  RankSession s;
  std::optional<LnsSettings> settings;
  std::vector<LnsHood> hoods;
  std::optional<Pool> pool;
  for (;;) {
    int source = 0, tag = 0;
    const std::string message = parallelReceive(0, &source, &tag);
    if (tag == kQuit) {
      if (message == kQuitRankLost) markParallelRankLost();
      return;
    }
    if (tag == kSession) {
      pool.reset();
      settings.reset();
      decodeSession(message, s);
      hoods = lnsHoods(s.options);
      settings.emplace(*s.instance, s.options);
      pool.emplace(*settings, hoods, 1);
      continue;
    }
    if (tag != kJob || !pool) continue;
    Worker& w = pool->workers()[0];
    std::string reply;
    w.busy = true;
    bool answered = false, stopped = false;
    const long long session = decodeJob(message).session;
    if (w.fd >= 0 && sendMessage(w.fd, message)) {
      // The worker's answer, or rank 0's word that its search has ended (kStop, of this
      // job's search): then the job is cut, its worker ended and started anew.
      // In between, its improvements go to rank 0 as they come (kImprove), and rank 0's
      // newer incumbents to the worker (kUpdate; not while its stream is backed up).
      for (;;) {
        pollfd p{w.fd, POLLIN, 0};
        const int ready = ::poll(&p, 1, 5);
        if (ready > 0) {
          answered = receiveMessage(w.fd, reply);
          if (answered && answerKind(reply) == kImprovement) {
            if (!parallelSend(0, kImprove, reply, kRankSilenceSeconds)) return;
            answered = false;
            continue;
          }
          break;
        }
        if (ready < 0 && errno != EINTR) break;
        int from = 0, tag2 = 0;
        while (!stopped && parallelProbe(&from, &tag2) && from == 0 &&
               (tag2 == kStop || tag2 == kUpdate)) {
          const std::string said = parallelReceive(0, &from, &tag2);
          if (tag2 == kUpdate) {
            sendUpdateUnlessBackedUp(w.fd, said);
            continue;
          }
          ByteReader word(said);
          long long of = 0;
          word.get(of);
          stopped = of == session;
        }
        if (stopped) break;
      }
    }
    if (stopped) {
      pool->cut(0);
      ByteWriter cut;
      cut.put(session);
      if (!parallelSend(0, kLost, cut.bytes, kRankSilenceSeconds)) return;
      continue;
    }
    if (answered) {
      w.busy = false;
      if (!parallelSend(0, kAnswer, reply, kRankSilenceSeconds)) return;
      continue;
    }
    pool->lost(0, true);
    ByteWriter lost;
    lost.put(session);
    if (!parallelSend(0, kLost, lost.bytes, kRankSilenceSeconds)) return;
  }
}

void releaseLnsRanks() {
  if (parallelRank() != 0) return;
  // After a rank was taken for dead the others end without MPI_Finalize too (which would wait
  // for the dead one).
  const std::string word = parallelRankLost() ? detail::kQuitRankLost : "";
  for (int rank = 1; rank < parallelSize(); ++rank)
    (void)parallelSend(rank, detail::kQuit, word, detail::kRankSilenceSeconds);
}

}  // namespace headstart
