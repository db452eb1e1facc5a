// Repair: from any schedule to a feasible one by sub-MILPs over a widening neighbourhood.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numeric>

#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <new>

#include "headstart/core/bytes.hpp"
#include "headstart/core/interrupt.hpp"
#include "headstart/core/random.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/milp/solve_types.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// How far apart in time a placed task and a freed task's window are (0 when they overlap).
double timeDistance(const Instance& inst, const ScheduledTask& placed, int freedTask) {
  const Task& t = inst.task(freedTask);
  if (placed.finish < t.releaseSeconds) return t.releaseSeconds - placed.finish;
  if (placed.start > t.deadlineSeconds) return placed.start - t.deadlineSeconds;
  return 0.0;
}

// The earliest finish of task k at `pos` on agent i, from the times of `current` (the state's
// timing without k): inserting k delays nothing, so k can finish no earlier there. Infinite
// where k cannot be timed there at all; `known` false where a task before it is not timed in
// `current` (no bound from it).
struct EarliestFinish {
  double finish = 0.0;
  bool known = true;
};
EarliestFinish earliestFinish(const Instance& inst, const SearchState& state,
                              const Schedule& current, int i, std::size_t pos, int k) {
  const std::vector<int>& seq = state.sequences()[i];
  EarliestFinish out;
  double start = inst.task(k).releaseSeconds;
  if (pos == 0) {
    start = std::max(start, inst.travelFromStart(i, k));
  } else if (const ScheduledTask& p = current.tasks[seq[pos - 1]]; p.agent >= 0) {
    start = std::max(start, p.finish + inst.travelBetween(i, seq[pos - 1], k));
  } else {
    out.known = false;
  }
  for (int c : inst.incomingOrder(k)) {
    const OrderConstraint& oc = inst.order()[c];
    if (state.agentOf(oc.before) < 0) return {kInf, true};  // k waits for a task that is out
    if (current.tasks[oc.before].agent >= 0)
      start = std::max(start, current.tasks[oc.before].finish + oc.waitSeconds);
    else
      out.known = false;
  }
  out.finish = start + inst.duration(i, k);
  return out;
}

// Inserts task k (out of the state) where `cost` of the re-timed schedule is lowest (of equal
// costs, the first position by agent, then place in its sequence); `cost` returns kInf for a
// position it refuses. False when every position is refused. `bound` gives a lower bound of
// `cost` at a position from k's earliest finish there (kInf: refused for certain), so that
// positions are timed in the order of their bounds and those that cannot win are not timed
// at all: the same choice as timing every one, a fraction of the work (each timing is the
// whole schedule: 12 s for one repair's insertions at 500 x 2000 before).
bool insertBest(SearchState& state, int k, const std::function<double(const Schedule&)>& cost,
                const std::function<double(const EarliestFinish&)>& bound) {
  const Instance& inst = state.instance();
  const Schedule current = state.timed().schedule;
  struct Candidate {
    double bound;
    int agent;
    std::size_t pos;
  };
  std::vector<Candidate> candidates;
  for (int i = 0; i < inst.numAgents(); ++i) {
    if (!inst.canDo(i, k)) continue;
    for (std::size_t pos = 0; pos <= state.sequences()[i].size(); ++pos) {
      const double b = bound(earliestFinish(inst, state, current, i, pos, k));
      if (b < kInf) candidates.push_back({b, i, pos});
    }
  }
  // By bound, then in the order of the full scan (stable sort keeps it).
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& x, const Candidate& y) { return x.bound < y.bound; });
  const auto before = [](const Candidate& x, const Candidate& y) {
    return x.agent < y.agent || (x.agent == y.agent && x.pos < y.pos);
  };
  double best = kInf;
  const Candidate* chosen = nullptr;
  for (const Candidate& cand : candidates) {
    if (chosen && (cand.bound > best || (cand.bound == best && before(*chosen, cand)))) continue;
    state.insert(cand.agent, cand.pos, k);
    const TimingResult timed = state.timed();
    state.remove(k);
    if (timed.schedule.tasks[k].agent < 0) continue;
    const double c = cost(timed.schedule);
    if (c < best || (c == best && c < kInf && chosen && before(cand, *chosen))) {
      best = c;
      chosen = &cand;
    }
  }
  if (!chosen || best == kInf) return false;
  state.insert(chosen->agent, chosen->pos, k);
  return true;
}

// The agents able to do task k, those fast enough to do it inside its window (release
// plus duration by the deadline) first, each group in random order.
std::vector<int> agentsInWindowFirst(const Instance& inst, int k, Rng& rng) {
  std::vector<int> fast, slow;
  const Task& t = inst.task(k);
  for (int i = 0; i < inst.numAgents(); ++i)
    if (inst.canDo(i, k))
      (t.releaseSeconds + inst.duration(i, k) <= t.deadlineSeconds + 1e-9 ? fast : slow)
          .push_back(i);
  for (auto* group : {&fast, &slow})
    for (std::size_t n = group->size(); n > 1; --n)
      std::swap((*group)[n - 1], (*group)[rng.below(n)]);
  fast.insert(fast.end(), slow.begin(), slow.end());
  return fast;
}

// The tasks a destroy step frees to make room for the late task L: L, what its order
// ancestors are (nearest first), what runs just before it on its agent, and the tasks in
// its window on a few of the agents able to do it.
std::vector<int> aroundLateTask(const Instance& inst, const Schedule& s, int late, int count,
                                Rng& rng) {
  const int T = inst.numTasks();
  std::vector<char> taken(T, 0);
  std::vector<int> out;
  auto take = [&](int k) {
    if (k >= 0 && !taken[k] && static_cast<int>(out.size()) < count) {
      taken[k] = 1;
      out.push_back(k);
    }
  };
  take(late);
  const auto seqs = agentSequences(s, inst.numAgents());
  for (std::size_t n = 0; n < out.size() && n < 3; ++n) {
    const int k = out[n];
    for (int c : inst.incomingOrder(k)) take(inst.order()[c].before);
    if (s.tasks[k].agent >= 0) {
      const auto& seq = seqs[s.tasks[k].agent];
      const auto at = std::find(seq.begin(), seq.end(), k) - seq.begin();
      if (at > 0) take(seq[at - 1]);
    }
  }
  // The tasks nearest to L in place that may run before it: on time, L may need one of
  // them just before it on its agent (its start position can be too far).
  const Task& t = inst.task(late);
  {
    std::vector<std::pair<double, int>> near;
    for (int j = 0; j < inst.numTasks(); ++j)
      if (j != late && inst.task(j).releaseSeconds < t.deadlineSeconds)
        near.push_back({std::hypot(inst.task(j).location.x - t.location.x,
                                   inst.task(j).location.y - t.location.y),
                        j});
    const std::size_t keep = std::min<std::size_t>(near.size(), 5);
    std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(keep), near.end());
    near.resize(keep);
    for (std::size_t n = near.size(); n > 1; --n) std::swap(near[n - 1], near[rng.below(n)]);
    for (std::size_t n = 0; n < near.size() && n < 3; ++n) take(near[n].second);
  }
  // The agents that could do L inside its window at all (release plus their duration by the
  // deadline) come first, in random order, then the other able ones: L can be on time only on
  // the first (at 50 x 500, seed 33006, the last late task sat on an agent too slow for its
  // window; 7 of the 50 agents were fast enough).
  const std::vector<int> agents = agentsInWindowFirst(inst, late, rng);
  for (int i : agents) {
    if (static_cast<int>(out.size()) >= count) break;
    std::vector<int> inWay;
    for (int j : seqs[i])
      if (s.tasks[j].finish > t.releaseSeconds && s.tasks[j].start < t.deadlineSeconds)
        inWay.push_back(j);
    for (std::size_t n = inWay.size(); n > 1; --n) std::swap(inWay[n - 1], inWay[rng.below(n)]);
    for (int j : inWay) take(j);
  }
  return out;
}

// Ruin and recreate on lateness (as insertion-based LNS for vehicle routing with time
// windows): free a late task and what stands in its way (or tasks at random, or tasks
// running near a random moment), re-insert them one by one, earliest deadline first with
// noise, each where the lateness grows least; keep the result when it is no later. No MILP:
// a few hundred iterations a second at 20 x 100. Returns the least late state found; its
// lateness is 0 when it is feasible.
SearchState latenessDescent(const Instance& inst, SearchState state, const RepairOptions& options,
                            Clock::time_point t0, double budgetSeconds, RepairResult& result,
                            const std::atomic<int>* raceOver = nullptr) {
  const int T = inst.numTasks();
  Rng rng(options.sub.seed + 7919);
  // Place what is out first.
  {
    std::vector<int> out = state.unscheduled();
    std::stable_sort(out.begin(), out.end(), [&](int a, int b) {
      return inst.task(a).deadlineSeconds < inst.task(b).deadlineSeconds;
    });
    for (int k : out) {
      if (since(t0) >= budgetSeconds || interruptRequested()) break;
      insertCheapest(state, k, 0.0, rng);
    }
  }
  Schedule current = state.timed().schedule;
  InsertionCost cost = insertionCost(inst, current);
  const SearchState first = state;
  SearchState best = state;
  InsertionCost bestCost = cost;
  const NeighbourhoodChooser randomTasks = lnsNeighbourhood("random");
  const NeighbourhoodChooser timeSlice = lnsNeighbourhood("time-slice");
  const int maxCount = std::max(4, std::min(20, T / 4));
  long long iteration = 0, sinceBest = 0;
  const auto stop = [&] {
    return since(t0) >= budgetSeconds || interruptRequested() ||
           (raceOver && raceOver->load(std::memory_order_relaxed) != 0);
  };
  while (bestCost.late > 1e-6 && sinceBest < options.descentStall && !stop()) {
    ++iteration;
    ++sinceBest;
    std::vector<int> lateTasks;
    for (int k = 0; k < T; ++k)
      if (current.tasks[k].agent < 0 ||
          current.tasks[k].finish > inst.task(k).deadlineSeconds + 1e-6)
        lateTasks.push_back(k);
    // Stuck for long: larger neighbourhoods (up to twice as many tasks) around the late ones.
    const int reach = sinceBest > 300 ? std::min(T, 2 * maxCount) : maxCount;
    const int count = 2 + static_cast<int>(rng.below(static_cast<std::uint64_t>(reach - 1)));
    std::vector<int> freed;
    const double pick = rng.uniform();
    if (!lateTasks.empty() && pick < 0.7) {
      const int late = lateTasks[rng.below(lateTasks.size())];
      freed = aroundLateTask(inst, current, late, count, rng);
    } else {
      freed = (pick < 0.85 ? randomTasks : timeSlice)(inst, current, count, rng);
    }
    SearchState trial = state;
    for (int k : freed) trial.remove(k);
    // Earliest deadline first, perturbed.
    std::vector<std::pair<double, int>> order;
    for (int k : freed)
      order.push_back(
          {inst.task(k).deadlineSeconds +
               rng.uniform(0.0, 0.3) * (inst.task(k).deadlineSeconds - inst.task(k).releaseSeconds),
           k});
    std::sort(order.begin(), order.end());
    // Half of the time the late task that seeded the neighbourhood goes back first.
    if (!lateTasks.empty() && pick < 0.7 && rng.bernoulli(0.5))
      std::stable_partition(order.begin(), order.end(),
                            [&](const auto& o) { return o.second == freed.front(); });
    const double noise = rng.bernoulli(0.3) ? 0.1 : 0.0;
    bool ok = true;
    for (const auto& [key, k] : order)
      if (!insertCheapest(trial, k, noise, rng)) {
        ok = false;
        break;
      }
    if (!ok) continue;
    const Schedule timed = trial.timed().schedule;
    const InsertionCost c = insertionCost(inst, timed);
    // No worse: accept (plateau moves included); worse: accept now and then, less often the
    // worse it is and the longer the search has run (simulated annealing on lateness). It
    // cools with the clock; in deterministic mode with the steps (over ten stalls' worth), so
    // that a machine's speed does not change which steps are taken.
    const double progress =
        options.deterministic
            ? static_cast<double>(iteration) / (10.0 * static_cast<double>(options.descentStall))
            : since(t0) / budgetSeconds;
    const double temperature = 0.5 * std::max(0.05, 1.0 - progress);
    const bool accept =
        !(cost < c) || (c.late < kUnplacedSeconds &&
                        rng.uniform() < std::exp(-(c.late - cost.late) / temperature));
    if (accept) {
      state = std::move(trial);
      current = timed;
      cost = c;
      if (c < bestCost) {
        if (c.late < bestCost.late - 1e-6) sinceBest = 0;
        best = state;
        bestCost = c;
      }
    }
    // Stuck far from the best: go back to it; stuck at it: start again from the first
    // state on another random path (the descent's luck differs a lot between paths).
    if (sinceBest > 0 && sinceBest % 200 == 0) {
      state = sinceBest % 400 == 0 ? first : best;
      current = state.timed().schedule;
      cost = insertionCost(inst, current);
    }
  }
  spdlog::debug("lateness descent: {} iterations in {:.2f} s, lateness {:.3f}", iteration,
                since(t0), bestCost.late);
  {
    const Schedule b = best.timed().schedule;
    for (int k = 0; k < T; ++k)
      if (b.tasks[k].agent >= 0 && b.tasks[k].finish > inst.task(k).deadlineSeconds + 1e-6)
        spdlog::debug("  late: {} on agent {} [{:.2f}, {:.2f}] window [{:.2f}, {:.2f}]",
                      inst.task(k).id, b.tasks[k].agent, b.tasks[k].start, b.tasks[k].finish,
                      inst.task(k).releaseSeconds, inst.task(k).deadlineSeconds);
  }
  result.descentIterations += iteration;
  return best;
}

void freeUntilTheRestIsFeasible(const Instance& inst, SearchState& state, std::vector<char>& freed);
Schedule insertFreedTasks(const Instance& inst, SearchState& state, std::vector<char>& freed,
                          const std::function<bool()>& timeUp = {});

// Racer w's own start (RepairOptions::racerStart, odd w), prepared as repair prepares the
// start: what breaks a constraint freed, then put back by cheapest feasible insertion.
// Nothing when there is none or it cannot be made.
std::optional<SearchState> racerOwnStart(const Instance& inst, const RepairOptions& options,
                                         int w) {
  if (!options.racerStart || w % 2 == 0) return std::nullopt;
  try {
    const Schedule s = options.racerStart(w);
    if (static_cast<int>(s.tasks.size()) != inst.numTasks()) return std::nullopt;
    SearchState state(inst, s);
    std::vector<char> freed(static_cast<std::size_t>(inst.numTasks()), 0);
    freeUntilTheRestIsFeasible(inst, state, freed);
    insertFreedTasks(inst, state, freed);
    return state;
  } catch (const std::exception& e) {
    spdlog::debug("repair racer {}: no start of its own: {}", w, e.what());
    return std::nullopt;
  }
}

// The descent raced over options.workers processes (this one and workers - 1 forked ones),
// each on its own random path (the descent's luck differs a lot between paths), the
// odd-numbered ones from a start of their own where RepairOptions::racerStart gives one: the
// first to reach no lateness ends every other through a flag in shared memory; otherwise
// each runs to its budget or stall. The least late result wins (this process's on a tie).
SearchState racedDescent(const Instance& inst, const SearchState& state,
                         const RepairOptions& options, Clock::time_point t0, double budgetSeconds,
                         RepairResult& result) {
  void* shared = ::mmap(nullptr, sizeof(std::atomic<int>), PROT_READ | PROT_WRITE,
                        MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (shared == MAP_FAILED) return latenessDescent(inst, state, options, t0, budgetSeconds, result);
  auto* over = new (shared) std::atomic<int>(0);
  struct Racer {
    pid_t pid = -1;
    int fd = -1;
  };
  std::vector<Racer> racers;
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  for (int w = 1; w < options.workers; ++w) {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0) break;
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(sv[0]);
      ::close(sv[1]);
      break;
    }
    if (pid == 0) {
      ::close(sv[0]);
      for (const Racer& r : racers) ::close(r.fd);
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(1);
      installWorkerInterruptHandlers();
      int rc = 0;
      try {
        RepairOptions mine = options;
        mine.sub.seed += 104729 * w;  // its own path
        RepairResult local;
        const std::optional<SearchState> own = racerOwnStart(inst, options, w);
        const SearchState best =
            latenessDescent(inst, own ? *own : state, mine, t0, budgetSeconds, local, over);
        const Schedule timed = best.timed().schedule;
        if (insertionCost(inst, timed).late <= 1e-6) over->store(1);
        ByteWriter out;
        out.put(local.descentIterations);
        out.put(timed.tasks);
        rc = sendMessage(sv[1], out.bytes) ? 0 : 3;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "headstart: repair racer %d: %s\n", w, e.what());
        rc = 2;
      }
      std::fflush(nullptr);
      ::_exit(rc);
    }
    ::close(sv[1]);
    racers.push_back({pid, sv[0]});
  }
  SearchState best = latenessDescent(inst, state, options, t0, budgetSeconds, result, over);
  InsertionCost bestCost = insertionCost(inst, best.timed().schedule);
  over->store(1);  // the others stop at their next step
  int won = 0;
  for (std::size_t i = 0; i < racers.size(); ++i) {
    std::string bytes;
    if (receiveMessage(racers[i].fd, bytes)) {
      try {
        ByteReader in(bytes);
        long long iterations = 0;
        Schedule s;
        in.get(iterations);
        in.get(s.tasks);
        result.descentIterations += iterations;
        if (static_cast<int>(s.tasks.size()) == inst.numTasks()) {
          SearchState theirs(inst, s);
          const InsertionCost c = insertionCost(inst, theirs.timed().schedule);
          if (c < bestCost) {
            best = std::move(theirs);
            bestCost = c;
            won = static_cast<int>(i) + 1;
          }
        }
      } catch (const std::exception&) {
        // A damaged answer is a racer lost: the others' results stand.
      }
    }
    ::close(racers[i].fd);
    int status = 0;
    while (::waitpid(racers[i].pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  over->~atomic();
  ::munmap(shared, sizeof(std::atomic<int>));
  spdlog::debug(
      "lateness descent raced over {} processes: {}'s path won, lateness {:.3f}", racers.size() + 1,
      won == 0 ? std::string("this process") : fmt::format("racer {}", won), bestCost.late);
  return best;
}

// Above this many tasks repair tries soft deadlines before the widening hard sub-MILPs.
constexpr int kSoftRepairAboveTasks = 40;
constexpr int kCapLatenessAboveTasks = 200;
// CP-SAT's repair: the tasks freed in its first round (then half as many again after each
// round that finds nothing less late).
constexpr int kCpSatFirstFreed = 40;
// The largest whole CP-SAT model repair builds (about 3 KB a variable: 2.1 GB at 740,268).
constexpr long long kWholeCpSatVariables = 1000000;
// The "elsewhere" rounds of soft repair (capped lateness only): agents per task, the most
// tasks freed, and the sub-solve's time cap against the others' (at 100 x 1000, seed 990001:
// 13 tasks freed on 3 agents each; lateness 0 within 5 s, not within 2 s).
constexpr std::size_t kElsewhereAgents = 3;
constexpr int kElsewhereMaxFreed = 40;
constexpr double kElsewhereCapFactor = 2.5;

// A sub-solve's wall-clock cap: its own cap (none in deterministic mode, where node caps
// decide) within what is left of the repair's limit.
double subSolveCap(const RepairOptions& options, double cap, double spent) {
  const double left = std::max(0.05, options.timeLimitSeconds - spent);
  return options.deterministic ? left : std::min(cap, left);
}

double lateness(const Instance& inst, const Schedule& s) {
  double total = 0.0;
  for (int k = 0; k < inst.numTasks(); ++k)
    total += std::max(0.0, s.tasks[k].finish - inst.task(k).deadlineSeconds);
  return total;
}

// Soft repair on CP-SAT: rounds of CP-SAT's scheduling model over a neighbourhood of the late
// tasks (each late task, its order ancestors, and the tasks that run inside its window on
// the agents able to do it), with lateness at a price, every finish capped at the later of
// its deadline and its finish now, the current schedule as the hint. A round that lowers the
// total lateness is taken; one that does not widens the next (up to every task). CP-SAT
// searches a neighbourhood of dozens of tasks where CBC's sub-MILPs solve a few.
std::optional<Schedule> cpsatSoftRepair(const Instance& inst, Schedule current,
                                        const RepairOptions& options, Clock::time_point t0,
                                        RepairResult& result) {
  const int T = inst.numTasks();
  double late = lateness(inst, current);
  Rng rng(static_cast<std::uint64_t>(options.sub.seed) + 1);
  int size = std::min(T, kCpSatFirstFreed);
  // Deterministic: each round's CP-SAT ends by its work limit (a share of the repair's
  // budget, not of what the clock has left), and a whole model that finds nothing ends the
  // repair, so that the rounds are the same on any machine while the clock allows them.
  bool wholeTried = false;
  const bool wholeFits = cpsatModelVariables(inst, kWholeCpSatVariables) <= kWholeCpSatVariables;
  const double workBudget =
      options.workBudgetSeconds > 0 ? options.workBudgetSeconds : options.timeLimitSeconds;
  while (late > 1e-6 && since(t0) < options.timeLimitSeconds - 0.05 && !interruptRequested() &&
         !(options.deterministic && wholeTried)) {
    ++result.rounds;
    std::vector<char> freed(T, 0);
    int count = 0;
    const auto take = [&](int k) {
      if (k >= 0 && !freed[k] && count < size) freed[k] = 1, ++count;
    };
    std::vector<int> lateTasks;
    for (int k = 0; k < T; ++k)
      if (current.tasks[k].finish > inst.task(k).deadlineSeconds + 1e-6) lateTasks.push_back(k);
    for (std::size_t n = lateTasks.size(); n > 1; --n)
      std::swap(lateTasks[n - 1], lateTasks[rng.below(n)]);
    const auto seqs = agentSequences(current, inst.numAgents());
    if (size >= T) {
      // The whole problem on CP-SAT, where its model fits in memory (tight 50 x 500: 740,268
      // variables, 2.1 GB); past that the rounds end here.
      if (!wholeFits) {
        result.message = fmt::format(
            "no feasible schedule found: CP-SAT's rounds reached every task, and its whole "
            "model (over {} variables) is not built; {} rounds ({:.1f} s)",
            kWholeCpSatVariables, result.rounds, since(t0));
        break;
      }
      std::fill(freed.begin(), freed.end(), 1);
      count = T;
    }
    // A few late tasks a round, each with what surrounds it: the neighbourhood of one late
    // task is its share of the round's size.
    const int share = std::max(10, size / 4);
    for (int k : lateTasks) {
      if (count >= size) break;
      const int until = std::min(size, count + share);
      const auto takeNear = [&](int j) {
        if (count < until) take(j);
      };
      take(k);
      // Its ancestors by order, nearest first.
      std::vector<int> chain{k};
      for (std::size_t n = 0; n < chain.size() && n < 4 && count < until; ++n)
        for (int c : inst.incomingOrder(chain[n])) {
          const int b = inst.order()[c].before;
          if (!freed[b]) chain.push_back(b);
          takeNear(b);
        }
      // What runs inside its window on the agents able to do it, widened by half the window,
      // the agents in random order.
      const Task& t = inst.task(k);
      const double pad = 0.5 * (t.deadlineSeconds - t.releaseSeconds);
      std::vector<int> agents;
      for (int i = 0; i < inst.numAgents(); ++i)
        if (inst.canDo(i, k)) agents.push_back(i);
      for (std::size_t n = agents.size(); n > 1; --n)
        std::swap(agents[n - 1], agents[rng.below(n)]);
      for (int i : agents) {
        if (count >= until) break;
        for (int j : seqs[i])
          if (current.tasks[j].finish > t.releaseSeconds - pad &&
              current.tasks[j].start < t.deadlineSeconds + pad)
            takeNear(j);
      }
    }
    SearchState roundState(inst, current);
    for (int k = 0; k < T; ++k)
      if (freed[k]) roundState.remove(k);
    SubproblemOptions sub = options.sub;
    sub.engine = SubproblemEngine::CpSat;
    sub.seed = static_cast<int>(result.rounds);
    const double left = options.timeLimitSeconds - since(t0);
    const bool whole = count == T;
    if (whole) {
      // Every task free: the whole problem with hard deadlines, for all the time left, the
      // least-late schedule its hint. On tight 20 x 100 sites CP-SAT's hard model found
      // schedules where its lateness-priced one lowered lateness round after round and did
      // not reach zero.
      sub.lateWeight = 0.0;
      sub.capLateness = false;
      sub.probing = true;
      sub.timeLimitSeconds = left;
      if (options.deterministic) sub.workLimit = std::max(0.1, 0.5 * workBudget);
      wholeTried = true;
    } else {
      sub.lateWeight = 100.0;
      sub.capLateness = true;
      sub.timeLimitSeconds = std::clamp(0.3 * left, std::min(left, 1.0), 10.0);
      if (options.deterministic) {
        sub.timeLimitSeconds = left;
        sub.workLimit = std::clamp(0.1 * workBudget, 0.5, 5.0);
      }
    }
    const SubproblemResult r = solveSubproblem(inst, roundState.sequences(), freed, sub, &current);
    const double newLate = r.schedule ? lateness(inst, *r.schedule) : kInf;
    spdlog::debug(
        "cp-sat repair {}: lateness {:.3f} ({} late), {} freed, {} CP-SAT variables, {} in "
        "{:.2f} s, lateness after {:.3f}",
        result.rounds, late, lateTasks.size(), count, r.numColumns, toString(r.status), r.seconds,
        newLate);
    result.freedTasks = count;
    if (r.status == SolveStatus::Error) {
      result.message = "CP-SAT's repair: " + r.message;
      break;
    }
    if (whole) {
      if (r.schedule && validateSchedule(inst, *r.schedule).feasible) return r.schedule;
      if (r.status == SolveStatus::Infeasible) {
        result.provenInfeasible = true;
        result.message =
            "the instance is infeasible: CP-SAT's whole model (exact at its resolution) has "
            "no schedule";
        result.leastLate = current;
        return std::nullopt;
      }
      continue;
    }
    if (newLate < late - 1e-6) {
      current = *r.schedule;
      late = newLate;
    } else {
      size = std::min(T, size + std::max(10, size / 2));
    }
  }
  if (late <= 1e-6 && validateSchedule(inst, current).feasible) return current;
  result.leastLate = current;
  return std::nullopt;
}

// Soft-deadline repair (penalised slack, as SCIP's repair heuristic): the freed tasks go
// where they are least late, then sub-MILPs with lateness at a price, each started from the
// current schedule (so lateness never grows), free the late tasks and those around them
// until nothing is late. Returns the feasible schedule, or nothing after a stall.
std::optional<Schedule> softRepair(const Instance& inst, SearchState state,
                                   const std::vector<int>& freedTasks,
                                   const std::vector<int>& preferred, const RepairOptions& options,
                                   Clock::time_point t0, RepairResult& result) {
  const int T = inst.numTasks();
  // Least total lateness of the placed tasks.
  const auto placedInsertionCost = [&](const Schedule& timed) {
    double total = 0.0;
    for (int j = 0; j < T; ++j)
      if (timed.tasks[j].agent >= 0)
        total += std::max(0.0, timed.tasks[j].finish - inst.task(j).deadlineSeconds);
    return total;
  };
  for (int k : freedTasks) {
    // No insertion makes a timed task earlier: the lateness now, plus k's own at the least.
    const double lateNow = placedInsertionCost(state.timed().schedule);
    const auto atLeast = [&](const EarliestFinish& e) {
      if (!std::isfinite(e.finish)) return kInf;
      return lateNow + (e.known ? std::max(0.0, e.finish - inst.task(k).deadlineSeconds) : 0.0);
    };
    if (!insertBest(state, k, placedInsertionCost, atLeast))
      return std::nullopt;  // no reachable place at all
  }
  TimingResult timed = state.timed();
  if (!timed.complete) return std::nullopt;
  Schedule current = timed.schedule;
  if (options.sub.engine == SubproblemEngine::CpSat)
    return cpsatSoftRepair(inst, current, options, t0, result);
  double late = lateness(inst, current);
  Rng rng(1);
  int size = 6, stall = 0;
  const int maxSize = std::min(T, std::max(options.maxFreed / 2, 8));
  SubproblemOptions sub = options.sub;
  sub.lateWeight = 100.0;
  // Above kCapLatenessAboveTasks tasks no task may get later than it is: at 100 x 1000 the
  // uncapped sub-MILP of 6 freed tasks had 14,326 columns and ended on its time cap at the
  // start it was given, every round.
  sub.capLateness = T > kCapLatenessAboveTasks;
  while (late > 1e-6 && stall < 12 && since(t0) < options.timeLimitSeconds) {
    ++result.rounds;
    // The late tasks, what runs just before them on their agents, then tasks at random.
    std::vector<char> freed(T, 0);
    std::vector<int> chosen;
    // With capped lateness, every other round after one without progress frees the late
    // task's place elsewhere (below), in a larger neighbourhood with a longer cap.
    const bool elsewhere = sub.capLateness && stall % 2 == 1;
    const int limit = elsewhere ? kElsewhereMaxFreed : size;
    auto take = [&](int k) {
      if (k >= 0 && !freed[k] && static_cast<int>(chosen.size()) < limit) {
        freed[k] = 1;
        chosen.push_back(k);
      }
    };
    std::vector<int> lateTasks;
    for (int k = 0; k < T; ++k)
      if (current.tasks[k].finish > inst.task(k).deadlineSeconds + 1e-6) lateTasks.push_back(k);
    for (std::size_t n = lateTasks.size(); n > 1; --n)
      std::swap(lateTasks[n - 1], lateTasks[rng.below(n)]);
    // One late task a round: small sub-MILPs solve within their caps; a big one with every
    // late task at once did not at 20 x 100.
    const std::size_t numLate = lateTasks.size();
    lateTasks.resize(1);
    const auto seqs = agentSequences(current, inst.numAgents());
    for (int k : lateTasks) take(k);
    if (elsewhere) {
      // The late task and its direct predecessors, each with the tasks that start before the
      // late task's deadline on the kElsewhereAgents agents where it alone would finish
      // earliest (from the agent's start): room on another agent, early. At 100 x 1000 (seed
      // 990001) the last late task's predecessor had to move onto a faster agent, early,
      // which no round around the task's own agent and window freed.
      // On those agents only the tasks that overlap the time from the target's release to the
      // late task's deadline are freed: smaller sub-MILPs (50 x 500, seed 33006: 18 tasks,
      // 9,221 columns, against 35 and 16,406 for every task before the deadline; 990001 is
      // repaired as before, with 10 tasks freed instead of 13).
      const int lateTask = lateTasks.front();
      const double lateDeadline = inst.task(lateTask).deadlineSeconds;
      std::vector<int> targets = {lateTask};
      for (int c : inst.incomingOrder(lateTask)) targets.push_back(inst.order()[c].before);
      std::vector<double> from(inst.numAgents(), kInf);  // kInf: the agent is not freed
      for (int k : targets) {
        take(k);
        std::vector<std::pair<double, int>> alone;
        for (int i = 0; i < inst.numAgents(); ++i)
          if (inst.canDo(i, k))
            alone.push_back({std::max(inst.task(k).releaseSeconds, inst.travelFromStart(i, k)) +
                                 inst.duration(i, k),
                             i});
        std::sort(alone.begin(), alone.end());
        for (std::size_t n = 0; n < alone.size() && n < kElsewhereAgents; ++n)
          from[alone[n].second] = std::min(from[alone[n].second], inst.task(k).releaseSeconds);
      }
      for (int i = 0; i < inst.numAgents(); ++i)
        if (from[i] < kInf)
          for (int j : seqs[i])
            if (current.tasks[j].finish > from[i] && current.tasks[j].start < lateDeadline) take(j);
    }
    // A late task is often late because a predecessor (by order constraint) is: its
    // ancestors, nearest first, and what runs just before each on its agent.
    for (std::size_t n = 0;
         !elsewhere && n < chosen.size() && static_cast<int>(chosen.size()) < size; ++n) {
      const int k = chosen[n];
      for (int c : inst.incomingOrder(k)) take(inst.order()[c].before);
      const auto& seq = seqs[current.tasks[k].agent];
      const auto at = std::find(seq.begin(), seq.end(), k) - seq.begin();
      if (at > 0) take(seq[at - 1]);
    }
    // The tasks in the way: on agents able to do a late task, those running inside its
    // window, nearest to its release first, on a few agents chosen at random each round.
    for (int k : lateTasks) {
      if (elsewhere) break;
      std::vector<int> agents;
      for (int i = 0; i < inst.numAgents(); ++i)
        if (inst.canDo(i, k)) agents.push_back(i);
      for (std::size_t n = agents.size(); n > 1; --n)
        std::swap(agents[n - 1], agents[rng.below(n)]);
      const Task& t = inst.task(k);
      for (int i : agents) {
        std::vector<int> inWay;
        for (int j : seqs[i])
          if (current.tasks[j].finish > t.releaseSeconds &&
              current.tasks[j].start < t.deadlineSeconds)
            inWay.push_back(j);
        for (int j : inWay) take(j);
        if (static_cast<int>(chosen.size()) >= size) break;
      }
    }
    SearchState roundState(inst, current);
    for (int k : chosen) roundState.remove(k);
    sub.timeLimitSeconds = subSolveCap(
        options, (elsewhere ? kElsewhereCapFactor : 1.0) * options.sub.timeLimitSeconds, since(t0));
    sub.seed = static_cast<int>(result.rounds);
    const SubproblemResult r =
        solveSubproblem(inst, roundState.sequences(), freed, sub, &current, preferred);
    const double newLate = r.schedule ? lateness(inst, *r.schedule) : kInf;
    spdlog::debug(
        "soft repair {}: lateness {:.3f}, {} freed ({} late), sub-MILP of {} columns ({} "
        "integer) {} in {:.2f} s after {} nodes (objective {:.3f}), lateness after {:.3f}",
        result.rounds, late, chosen.size(), numLate, r.numColumns, r.numIntegers,
        toString(r.status), r.seconds, r.nodes, r.objective, newLate);
    if (newLate < late - 1e-6) {
      current = *r.schedule;
      late = newLate;
      stall = 0;
      size = std::max(6, size - 2);
    } else {
      ++stall;
      size = std::min(maxSize, size + 2);
    }
    result.freedTasks = static_cast<int>(chosen.size());
  }
  if (late <= 1e-6 && validateSchedule(inst, current).feasible) return current;
  result.leastLate = current;
  return std::nullopt;
}

// Step 1: frees what the start leaves out or cannot time, then whatever breaks a constraint
// in the re-timed rest, until the rest (the fixed part) is feasible on its own.
void freeUntilTheRestIsFeasible(const Instance& inst, SearchState& state,
                                std::vector<char>& freed) {
  const int T = inst.numTasks();
  for (int k : state.unscheduled()) freed[k] = 1;
  for (int pass = 0; pass <= T; ++pass) {
    const TimingResult timed = state.timed();
    std::vector<int> bad;
    for (int k = 0; k < T; ++k) {
      if (freed[k]) continue;
      if (timed.schedule.tasks[k].agent < 0) bad.push_back(k);  // blocked: deadlock or leg
    }
    if (bad.empty()) {
      // The placed part, validated alone: unplaced tasks count as violations, ignore them.
      const ValidationReport r = validateSchedule(inst, timed.schedule);
      for (int k = 0; k < T; ++k)
        if (!freed[k] && !r.tasks[k].feasible) bad.push_back(k);
    }
    if (bad.empty()) return;
    for (int k : bad) {
      freed[k] = 1;
      state.remove(k);
    }
  }
}

// Step 1b: cheapest feasible insertion, earliest deadline first: most freed tasks fit
// somewhere without moving anything else, and what does not goes to the sub-MILPs. Returns
// the placed part's times.
// the placed part's times. `timeUp`, when given, ends the insertions early (what is left stays
// freed, for the sub-solves).
Schedule insertFreedTasks(const Instance& inst, SearchState& state, std::vector<char>& freed,
                          const std::function<bool()>& timeUp) {
  const int T = inst.numTasks();
  std::vector<int> order;
  for (int k = 0; k < T; ++k)
    if (freed[k]) order.push_back(k);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return inst.task(a).deadlineSeconds < inst.task(b).deadlineSeconds;
  });
  for (int k : order) {
    if (timeUp && timeUp()) break;
    // The smallest makespan among positions that keep every placed task feasible.
    const auto makespanIfFeasible = [&](const Schedule& timed) {
      if (timed.tasks[k].finish > inst.task(k).deadlineSeconds + 1e-6) return kInf;
      const ValidationReport r = validateSchedule(inst, timed);
      for (int j = 0; j < T; ++j)
        if (!(freed[j] && j != k) && !r.tasks[j].feasible) return kInf;
      return r.makespan;
    };
    // No insertion makes a timed task earlier: the makespan now, or k's finish, at the least;
    // a position where k cannot be on time is refused for certain.
    double makespanNow = 0.0;
    for (const ScheduledTask& t : state.timed().schedule.tasks)
      if (t.agent >= 0) makespanNow = std::max(makespanNow, t.finish);
    const auto atLeast = [&](const EarliestFinish& e) {
      if (!std::isfinite(e.finish)) return kInf;
      if (!e.known) return makespanNow;
      return e.finish > inst.task(k).deadlineSeconds + 1e-6 ? kInf
                                                            : std::max(makespanNow, e.finish);
    };
    if (insertBest(state, k, makespanIfFeasible, atLeast)) freed[k] = 0;
  }
  return state.timed().schedule;
}

// Step 2: re-insert the violators by sub-MILPs, each round freeing more of the placed tasks
// nearest in time to them, until one is feasible, the whole problem is proven infeasible, or
// the size or time runs out (result's message says which).
void widenedSubMilpRepair(const Instance& inst, const SearchState& state,
                          const std::vector<char>& freed, const std::vector<int>& violators,
                          const Schedule& fixedTimes, const std::vector<int>& preferred,
                          const RepairOptions& options, Clock::time_point t0,
                          RepairResult& result) {
  const int T = inst.numTasks();
  std::vector<int> byDistance;
  for (int k = 0; k < T; ++k)
    if (!freed[k]) byDistance.push_back(k);
  std::vector<double> distance(T, 0.0);
  for (int k : byDistance) {
    double d = kInf;
    for (int f : violators) d = std::min(d, timeDistance(inst, fixedTimes.tasks[k], f));
    distance[k] = d;
  }
  std::stable_sort(byDistance.begin(), byDistance.end(),
                   [&](int a, int b) { return distance[a] < distance[b]; });
  const int maxFreed = std::min(T, std::max(options.maxFreed, static_cast<int>(violators.size())));
  int extra = 0;
  while (!result.schedule) {
    std::vector<char> roundFreed = freed;
    SearchState roundState = state;
    for (int n = 0; n < extra && n < static_cast<int>(byDistance.size()); ++n) {
      roundFreed[byDistance[n]] = 1;
      roundState.remove(byDistance[n]);
    }
    const int count = static_cast<int>(std::count(roundFreed.begin(), roundFreed.end(), 1));
    // The sub-MILP's size, about: each freed task on each able agent, before or after each
    // task there and each other freed one. Past the full MILP's own limit it is not built (at
    // 500 x 2000, 460 tasks left out of an empty start made one that filled 23 GB).
    double columns = 0.0;
    for (int k = 0; k < T; ++k)
      if (roundFreed[k])
        for (int i = 0; i < inst.numAgents(); ++i)
          if (inst.canDo(i, k))
            columns += 1.0 + static_cast<double>(roundState.sequences()[i].size() + count);
    if (columns > kMaxMilpSequencingColumns) {
      result.message = fmt::format(
          "no feasible schedule found: {} tasks left to re-insert, a sub-MILP of about {:.0f} "
          "columns (over the limit of {:.0f}); {} rounds ({:.1f} s)",
          count, columns, kMaxMilpSequencingColumns, result.rounds, since(t0));
      break;
    }
    ++result.rounds;
    result.freedTasks = count;
    SubproblemOptions sub = options.sub;
    sub.timeLimitSeconds = subSolveCap(options, sub.timeLimitSeconds, since(t0));
    const SubproblemResult r =
        solveSubproblem(inst, roundState.sequences(), roundFreed, sub, nullptr, preferred);
    if (r.schedule && validateSchedule(inst, *r.schedule).feasible) {
      result.schedule = r.schedule;
      break;
    }
    const bool everything = count == T;
    if (everything && r.status == SolveStatus::Infeasible) {
      result.provenInfeasible = true;
      result.message =
          "the instance is infeasible: with every task freed, the sub-MILP (the "
          "whole problem) has no solution";
      break;
    }
    if (count >= maxFreed || since(t0) >= options.timeLimitSeconds) {
      result.message = fmt::format(
          "no feasible schedule found: {} tasks freed in {} rounds ({:.1f} s); last "
          "sub-solve {}{}",
          count, result.rounds, since(t0), toString(r.status),
          r.message.empty() ? "" : ": " + r.message);
      break;
    }
    const int room = maxFreed - static_cast<int>(violators.size());
    extra = std::min(room, std::max(2 * extra, std::max(2, static_cast<int>(violators.size()))));
  }
}

// What a repaired schedule changed against its start, counted and said.
void describeRepair(const Instance& inst, const Schedule& start, RepairResult& result) {
  const int T = inst.numTasks();
  for (int k = 0; k < T; ++k) {
    const ScheduledTask& a = start.tasks[k];
    const ScheduledTask& b = result.schedule->tasks[k];
    if (a.agent != b.agent) ++result.reassignedTasks;
    if (a.agent < 0 || std::abs(a.start - b.start) > 1e-6) ++result.retimedTasks;
  }
  result.message = fmt::format(
      "{} of {} tasks violated a constraint; {} reassigned, {} retimed; {}{} sub-MILP "
      "rounds ({} tasks freed in the last)",
      result.violatedTasks, T, result.reassignedTasks, result.retimedTasks,
      result.descentIterations > 0
          ? fmt::format("{} ruin-and-recreate steps on lateness, ", result.descentIterations)
          : std::string(),
      result.rounds, result.freedTasks);
}

// Where repair ends without a feasible schedule and no soft round left a least-late one: the
// start as timed in its own order, when that is complete (every task placed, some late), so
// that a run reports how close it came (large instances where the rounds ran out of time).
void keepLeastLate(const Instance& inst, const Schedule& start, RepairResult& result) {
  const TimingResult timed = SearchState(inst, start).timed();
  if (timed.complete &&
      (!result.leastLate || lateness(inst, timed.schedule) < lateness(inst, *result.leastLate)))
    result.leastLate = timed.schedule;
}

}  // namespace

RepairResult repairSchedule(const Instance& inst, const Schedule& start,
                            const RepairOptions& options) {
  const auto t0 = Clock::now();
  const int T = inst.numTasks();
  RepairResult result;
  if (static_cast<int>(start.tasks.size()) != T)
    throw std::invalid_argument("repairSchedule: the start has the wrong number of tasks");
  const ValidationReport startReport = validateSchedule(inst, start);
  for (const auto& v : startReport.tasks) result.violatedTasks += v.feasible ? 0 : 1;
  if (startReport.feasible) {
    result.schedule = start;
    result.startFeasible = true;
    result.seconds = since(t0);
    result.message = "the start is feasible";
    return result;
  }

  SearchState state(inst, start);
  std::vector<char> freed(T, 0);
  std::vector<int> preferred(T, -1);
  for (int k = 0; k < T; ++k)
    if (start.tasks[k].agent >= 0 && start.tasks[k].agent < inst.numAgents())
      preferred[k] = start.tasks[k].agent;
  freeUntilTheRestIsFeasible(inst, state, freed);
  // At most a third of the time for the insertions (each times the whole schedule for every
  // position that may win: seconds at 500 x 2000), none of it cut in deterministic mode.
  const auto insertionsTimeUp = [&] {
    return interruptRequested() ||
           (!options.deterministic && since(t0) >= options.timeLimitSeconds / 3.0);
  };
  const Schedule fixedTimes = insertFreedTasks(inst, state, freed, insertionsTimeUp);
  std::vector<int> violators;
  for (int k = 0; k < T; ++k)
    if (freed[k]) violators.push_back(k);

  if (violators.empty()) {
    result.schedule = fixedTimes;
    result.rounds = 0;
  } else if (T > kSoftRepairAboveTasks) {
    // Large instances: soft deadlines first (the hard widening below needs neighbourhoods
    // too large to solve there). Small ones: the hard widening reaches the whole problem
    // quickly, and soft rounds first only cost time (measured at 10 x 20: 90% of starts
    // repaired within 10 s instead of 100%).
    // Ruin and recreate on lateness first (fast, no MILP); what it leaves late goes to the
    // soft sub-MILPs, started from its least late schedule.
    const SearchState descended =
        options.descentStall <= 0 ? state
        : options.workers > 1 && !options.deterministic
            ? racedDescent(inst, state, options, t0, 0.6 * options.timeLimitSeconds, result)
            : latenessDescent(inst, state, options, t0, 0.6 * options.timeLimitSeconds, result);
    const TimingResult descendedTimes = descended.timed();
    const Schedule& timed = descendedTimes.schedule;
    if (insertionCost(inst, timed).late <= 1e-6 && validateSchedule(inst, timed).feasible)
      result.schedule = timed;
    else if (auto soft = softRepair(inst, descended, {}, preferred, options, t0, result))
      result.schedule = soft;
    else if (descendedTimes.complete && !result.leastLate)
      result.leastLate = timed;
  }
  if (!result.schedule)
    widenedSubMilpRepair(inst, state, freed, violators, fixedTimes, preferred, options, t0, result);
  if (result.schedule) describeRepair(inst, start, result);
  if (!result.schedule && !result.provenInfeasible) keepLeastLate(inst, start, result);
  result.seconds = since(t0);
  return result;
}

}  // namespace headstart
