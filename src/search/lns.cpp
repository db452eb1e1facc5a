// Large-neighbourhood search over sub-MILPs, with adaptive neighbourhood sizes.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "headstart/core/interrupt.hpp"
#include "headstart/core/parallel.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/world/instance.hpp"
#include "lns_step.hpp"

namespace headstart {

namespace {

// `count` distinct tasks of `pool` in a seeded random order.
std::vector<int> sample(std::vector<int> pool, int count, Rng& rng) {
  for (std::size_t n = pool.size(); n > 1; --n) std::swap(pool[n - 1], pool[rng.below(n)]);
  pool.resize(std::min(pool.size(), static_cast<std::size_t>(std::max(0, count))));
  return pool;
}

std::vector<int> allTasks(const Instance& inst) {
  std::vector<int> v(inst.numTasks());
  std::iota(v.begin(), v.end(), 0);
  return v;
}

std::vector<int> randomTasks(const Instance& inst, const Schedule&, int count, Rng& rng) {
  return sample(allTasks(inst), count, rng);
}

// Whole sequences of agents taken in random order until `count` tasks are free.
std::vector<int> agentTasks(const Instance& inst, const Schedule& s, int count, Rng& rng) {
  std::vector<int> agents(inst.numAgents());
  std::iota(agents.begin(), agents.end(), 0);
  agents = sample(agents, inst.numAgents(), rng);
  std::vector<int> out;
  for (int a : agents) {
    if (static_cast<int>(out.size()) >= count) break;
    for (int k = 0; k < inst.numTasks(); ++k)
      if (s.tasks[k].agent == a) out.push_back(k);
  }
  if (static_cast<int>(out.size()) > count) out = sample(out, count, rng);
  return out;
}

// The tasks running nearest to a random moment.
std::vector<int> timeSlice(const Instance& inst, const Schedule& s, int count, Rng& rng) {
  const double at = rng.uniform(0.0, makespan(s));
  std::vector<int> tasks = allTasks(inst);
  auto gap = [&](int k) {
    const auto& t = s.tasks[k];
    return at < t.start ? t.start - at : (at > t.finish ? at - t.finish : 0.0);
  };
  std::stable_sort(tasks.begin(), tasks.end(), [&](int a, int b) { return gap(a) < gap(b); });
  tasks.resize(std::min<std::size_t>(tasks.size(), static_cast<std::size_t>(count)));
  return tasks;
}

// A random task and those nearest to it in place and in window.
std::vector<int> relatedTasks(const Instance& inst, const Schedule&, int count, Rng& rng) {
  const int seed = static_cast<int>(rng.below(static_cast<std::uint64_t>(inst.numTasks())));
  const double diag = std::hypot(inst.data().siteWidthMeters, inst.data().siteHeightMeters);
  const double horizon = std::max(1e-9, inst.latestDeadline());
  auto mid = [&](int k) {
    return 0.5 * (inst.task(k).releaseSeconds + inst.task(k).deadlineSeconds);
  };
  auto rel = [&](int k) {
    const Point a = inst.task(seed).location, b = inst.task(k).location;
    return std::hypot(a.x - b.x, a.y - b.y) / diag + std::abs(mid(seed) - mid(k)) / horizon;
  };
  std::vector<int> tasks = allTasks(inst);
  std::stable_sort(tasks.begin(), tasks.end(), [&](int a, int b) { return rel(a) < rel(b); });
  tasks.resize(std::min<std::size_t>(tasks.size(), static_cast<std::size_t>(count)));
  return tasks;
}

// The tasks that set the makespan: the last to finish, what precedes it on its agent and by
// order constraints, going back in time; then random others.
std::vector<int> criticalTasks(const Instance& inst, const Schedule& s, int count, Rng& rng) {
  const int T = inst.numTasks();
  std::vector<char> in(T, 0);
  std::vector<int> out;
  // Among the tasks within 1% of the makespan, one at random.
  const double ms = makespan(s);
  std::vector<int> late;
  for (int k = 0; k < T; ++k)
    if (s.tasks[k].finish >= ms - 0.01 * ms - 1e-9) late.push_back(k);
  std::vector<int> frontier = {late[rng.below(late.size())]};
  while (!frontier.empty() && static_cast<int>(out.size()) < count) {
    const int k = frontier.back();
    frontier.pop_back();
    if (in[k]) continue;
    in[k] = 1;
    out.push_back(k);
    // The task just before k on its agent.
    int prev = -1;
    for (int j = 0; j < T; ++j)
      if (s.tasks[j].agent == s.tasks[k].agent && s.tasks[j].start < s.tasks[k].start &&
          (prev < 0 || s.tasks[j].start > s.tasks[prev].start))
        prev = j;
    for (int c : inst.incomingOrder(k)) frontier.insert(frontier.begin(), inst.order()[c].before);
    if (prev >= 0) frontier.push_back(prev);
  }
  if (static_cast<int>(out.size()) < count) {
    std::vector<int> rest;
    for (int k = 0; k < T; ++k)
      if (!in[k]) rest.push_back(k);
    for (int k : sample(rest, count - static_cast<int>(out.size()), rng)) out.push_back(k);
  }
  return out;
}

}  // namespace

NeighbourhoodChooser predictedNeighbourhood(std::vector<double> probability, int numAgents,
                                            int numTasks) {
  if (static_cast<int>(probability.size()) != numAgents * numTasks)
    throw std::invalid_argument("predictedNeighbourhood: the prediction has the wrong size");
  return [p = std::move(probability), numAgents, numTasks](const Instance& inst, const Schedule& s,
                                                           int count, Rng& rng) {
    const int T = inst.numTasks();
    if (T != numTasks || inst.numAgents() != numAgents)
      throw std::invalid_argument("predictedNeighbourhood: made for another instance");
    std::vector<double> doubt(T);
    double total = 0.0;
    for (int k = 0; k < T; ++k) {
      const int a = s.tasks[k].agent;
      doubt[k] = 1.05 - (a >= 0 ? p[a * T + k] : 0.0);
      total += doubt[k];
    }
    double u = rng.uniform(0.0, total);
    int seed = T - 1;
    for (int k = 0; k < T; ++k) {
      u -= doubt[k];
      if (u <= 0) {
        seed = k;
        break;
      }
    }
    const double diag = std::hypot(inst.data().siteWidthMeters, inst.data().siteHeightMeters);
    const double horizon = std::max(1e-9, inst.latestDeadline());
    auto mid = [&](int k) {
      return 0.5 * (inst.task(k).releaseSeconds + inst.task(k).deadlineSeconds);
    };
    auto score = [&](int k) {
      const Point a = inst.task(seed).location, b = inst.task(k).location;
      const double rel =
          std::hypot(a.x - b.x, a.y - b.y) / diag + std::abs(mid(seed) - mid(k)) / horizon;
      return rel * (1.6 - doubt[k]);  // nearer, and doubted, first
    };
    std::vector<int> tasks = allTasks(inst);
    std::stable_sort(tasks.begin(), tasks.end(), [&](int a, int b) {
      if (a == seed || b == seed) return a == seed && b != seed;
      return score(a) < score(b);
    });
    tasks.resize(std::min<std::size_t>(tasks.size(), static_cast<std::size_t>(count)));
    return tasks;
  };
}

std::vector<std::string> lnsNeighbourhoodNames() {
  return {"random", "agents", "time-slice", "related", "critical"};
}

NeighbourhoodChooser lnsNeighbourhood(const std::string& name) {
  if (name == "random") return randomTasks;
  if (name == "agents") return agentTasks;
  if (name == "time-slice") return timeSlice;
  if (name == "related") return relatedTasks;
  if (name == "critical") return criticalTasks;
  throw std::invalid_argument("improveByLns: unknown neighbourhood \"" + name + "\"");
}

namespace detail {

std::vector<LnsHood> lnsHoods(const LnsOptions& options) {
  std::vector<LnsHood> hoods;
  const std::vector<std::string> names =
      options.neighbourhoods.empty() ? lnsNeighbourhoodNames() : options.neighbourhoods;
  for (const auto& n : names)
    hoods.push_back({n, lnsNeighbourhood(n), {n, 0, 0, 0, options.initialDifficulty}});
  if (options.learned)
    hoods.push_back({"learned", options.learned, {"learned", 0, 0, 0, options.initialDifficulty}});
  if (options.selector)
    hoods.push_back(
        {"selector", options.selector, {"selector", 0, 0, 0, options.initialDifficulty}});
  return hoods;
}

int drawHood(const std::vector<LnsHood>& hoods, std::size_t among, Rng& rng) {
  among = std::min(among, hoods.size());
  std::vector<int> untried;
  for (std::size_t i = 0; i < among; ++i)
    if (hoods[i].stats.tries == 0) untried.push_back(static_cast<int>(i));
  if (!untried.empty()) return untried[rng.below(untried.size())];
  return static_cast<int>(rng.below(among));
}

LnsIncumbent::LnsIncumbent(const Schedule& s)
    : schedule(s), makespan(headstart::makespan(s)), total(totalFinish(s)) {}

LnsIncumbent::Verdict LnsIncumbent::offer(const Instance& instance, const Schedule& candidate) {
  if (!validateSchedule(instance, candidate).feasible) return Verdict::Rejected;
  const double ms = headstart::makespan(candidate), tf = totalFinish(candidate);
  const bool better = ms < makespan - 1e-9;
  if (!better && !(ms <= makespan + 1e-9 && tf < total - 1e-9)) return Verdict::Rejected;
  schedule = candidate;
  total = tf;
  if (better) makespan = ms;
  return better ? Verdict::Better : Verdict::Tie;
}

LnsSettings::LnsSettings(const Instance& inst, const LnsOptions& o) : instance(inst), options(o) {
  const int T = inst.numTasks();
  minFreed = std::clamp(o.minFreed, 1, T);
  maxFreed = std::clamp(o.maxFreed, minFreed, T);
  insertions = o.insertionsPerMilp >= 0 ? o.insertionsPerMilp : T > 40 ? 50 : 0;
}

int LnsSettings::sizeOf(const LnsHood& h) const {
  return minFreed + static_cast<int>(std::lround(h.stats.difficulty * (maxFreed - minFreed)));
}

StopReason lnsShouldStop(const LnsOptions& options, double makespan, long long stall,
                         long long iterations) {
  if (makespan <= options.targetMakespan) return StopReason::Target;
  if (options.maxStall > 0 && stall >= options.maxStall) return StopReason::Stall;
  if (interruptRequested()) return StopReason::Interrupted;
  if (options.maxIterations > 0 && iterations >= options.maxIterations)
    return StopReason::Iterations;
  return StopReason::None;
}

LnsSearch::LnsSearch(const Instance& instance, const Schedule& start, const LnsOptions& options)
    : hoods(lnsHoods(options)), settings(instance, options), best(start), rng(options.seed) {
  result.startMakespan = best.makespan;
  result.stopReason = StopReason::TimeLimit;
}

LnsResult LnsSearch::finish(double seconds) {
  for (const auto& h : hoods) result.neighbourhoods.push_back(h.stats);
  result.schedule = best.schedule;
  result.makespan = best.makespan;
  result.seconds = seconds;
  return std::move(result);
}

double nextDifficulty(double difficulty, bool solved) {
  return solved ? std::min(1.0, difficulty + 0.1 * (1.0 - difficulty) + 0.01)
                : std::max(0.0, 0.8 * difficulty);
}

}  // namespace detail

std::optional<Schedule> reinsertFreed(const Instance& inst, const Schedule& incumbent,
                                      const std::vector<int>& freed, Rng& rng) {
  const int T = inst.numTasks();
  SearchState trial(inst, incumbent);
  std::vector<std::pair<double, int>> order;
  for (int k : freed)
    if (k >= 0 && k < T && trial.agentOf(k) >= 0) {
      trial.remove(k);
      const Task& t = inst.task(k);
      order.push_back(
          {t.deadlineSeconds + rng.uniform(0.0, 0.5) * (t.deadlineSeconds - t.releaseSeconds), k});
    }
  std::sort(order.begin(), order.end());
  for (const auto& [key, k] : order)
    if (!insertCheapest(trial, k, 0.0, rng)) return std::nullopt;
  const TimingResult timed = trial.timed();
  if (!timed.complete || insertionCost(inst, timed.schedule).late > 1e-9) return std::nullopt;
  return timed.schedule;
}

namespace detail {

LnsStepOutcome lnsStep(const LnsSettings& c, std::vector<LnsHood>& hoods, int hood,
                       const Schedule& incumbent, Rng& rng,
                       const std::function<double()>& secondsLeft, const LnsOffer& offer,
                       long long iteration, const std::function<void()>& between) {
  const Instance& inst = c.instance;
  const int T = inst.numTasks();
  LnsHood& h = hoods[hood];
  LnsStepOutcome out;
  const int count = c.sizeOf(h);
  std::vector<char> freed(T, 0);
  for (int k : h.choose(inst, incumbent, count, rng))
    if (k >= 0 && k < T) freed[k] = 1;
  SearchState state(inst, incumbent);
  std::vector<int> preferred(T, -1);
  for (int k = 0; k < T; ++k) {
    preferred[k] = incumbent.tasks[k].agent;
    if (freed[k]) state.remove(k);
  }
  SubproblemOptions sub = c.options.sub;
  // Deterministic rounds: a sub-solve ends on its node cap, never on its own wall-clock cap,
  // so that a loaded or slower machine gives the same schedule (only the search's time is).
  sub.timeLimitSeconds = std::min(c.options.deterministic ? kInf : sub.timeLimitSeconds,
                                  std::max(0.01, secondsLeft()));
  sub.seed = static_cast<int>(rng.below(1u << 30)) + 1;
  const SubproblemResult r =
      solveSubproblem(inst, state.sequences(), freed, sub, &incumbent, preferred);
  out.solved = r.status == SolveStatus::Optimal;
  // The insertion steps below already draw their sizes from the new difficulty.
  if (out.solved) ++h.stats.solvedOptimal;
  h.stats.difficulty = nextDifficulty(h.stats.difficulty, out.solved);
  spdlog::debug(
      "lns {} {}: {} freed, {} columns ({} integer), {} after {:.3f} s, {} nodes, "
      "makespan {:.3f}",
      iteration, h.name, count, r.numColumns, r.numIntegers, toString(r.status), r.seconds, r.nodes,
      r.schedule ? makespan(*r.schedule) : kInf);
  if (r.schedule && offer(*r.schedule, hood)) {
    out.stop = true;
    return out;
  }
  // Cheap steps between two sub-MILPs: the same neighbourhoods, re-inserted by insertion.
  for (int n = 0; n < c.insertions && !out.stop; ++n) {
    if (interruptRequested() || secondsLeft() <= 0) break;
    if (between) between();
    const int gi = static_cast<int>(rng.below(hoods.size()));
    const LnsHood& g = hoods[gi];
    const std::vector<int> freedNow = g.choose(inst, incumbent, c.sizeOf(g), rng);
    ++out.insertionSteps;
    if (const auto put = reinsertFreed(inst, incumbent, freedNow, rng)) out.stop = offer(*put, gi);
  }
  return out;
}

}  // namespace detail

LnsResult improveByLns(const Instance& inst, const Schedule& start, const LnsOptions& options) {
  using namespace detail;
  const auto t0 = LnsClock::now();
  if (!validateSchedule(inst, start).feasible)
    throw std::invalid_argument("improveByLns: the start is not feasible (repair it first)");
  if (options.workers > 1 || options.deterministic ||
      (options.acrossRanks && parallelSize() > 1 && parallelRank() == 0))
    return improveByParallelLns(inst, start, options);
  LnsSearch search(inst, start, options);
  // (References, not a structured binding: clang 14 cannot capture those in lambdas.)
  std::vector<LnsHood>& hoods = search.hoods;
  const LnsSettings& settings = search.settings;
  LnsIncumbent& best = search.best;
  Rng& rng = search.rng;
  LnsResult& result = search.result;
  long long stall = 0;
  // Takes a candidate; true when the search must stop (the callback).
  const LnsOffer offer = [&](const Schedule& candidate, int hood) {
    if (best.offer(inst, candidate) != LnsIncumbent::Verdict::Better) return false;
    stall = 0;
    ++result.improvements;
    ++hoods[hood].stats.improvements;
    result.trajectory.push_back({secondsSince(t0), best.makespan, -kInf});
    if (options.onBetterSchedule) options.onBetterSchedule(best.schedule);
    if (options.onIncumbent && !options.onIncumbent(secondsSince(t0), best.makespan)) {
      result.stopReason = StopReason::Callback;
      return true;
    }
    return false;
  };
  const std::function<double()> secondsLeft = [&] {
    return options.timeLimitSeconds - secondsSince(t0);
  };
  double lastProgress = secondsSince(t0);
  while (true) {
    if (options.onProgress && secondsSince(t0) - lastProgress >= options.progressSeconds) {
      lastProgress = secondsSince(t0);
      options.onProgress(lastProgress, result.iterations, best.makespan);
    }
    const StopReason why = lnsShouldStop(options, best.makespan, stall, result.iterations);
    if (why != StopReason::None) {
      result.stopReason = why;
      break;
    }
    if (secondsLeft() <= 0) break;
    ++result.iterations;
    ++stall;
    const int hood = drawHood(hoods, hoods.size(), rng);
    ++hoods[hood].stats.tries;
    const LnsStepOutcome step =
        lnsStep(settings, hoods, hood, best.schedule, rng, secondsLeft, offer, result.iterations);
    result.insertionSteps += step.insertionSteps;
    if (step.stop) break;
  }
  return search.finish(secondsSince(t0));
}

}  // namespace headstart
