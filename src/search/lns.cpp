// Large-neighbourhood search over sub-MILPs, with adaptive neighbourhood sizes.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "headstart/core/interrupt.hpp"
#include "headstart/schedule/validator.hpp"
#include "headstart/search/lns.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double totalFinish(const Schedule& s) {
  double sum = 0.0;
  for (const auto& t : s.tasks) sum += t.finish;
  return sum;
}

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

struct Neighbourhood {
  std::string name;
  NeighbourhoodChooser choose;
  NeighbourhoodStats stats;
};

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

LnsResult improveByLns(const Instance& inst, const Schedule& start, const LnsOptions& options) {
  const auto t0 = Clock::now();
  if (!validateSchedule(inst, start).feasible)
    throw std::invalid_argument("improveByLns: the start is not feasible (repair it first)");
  const int T = inst.numTasks();
  std::vector<Neighbourhood> hoods;
  const std::vector<std::string> names =
      options.neighbourhoods.empty() ? lnsNeighbourhoodNames() : options.neighbourhoods;
  for (const auto& n : names)
    hoods.push_back({n, lnsNeighbourhood(n), {n, 0, 0, 0, options.initialDifficulty}});
  if (options.learned)
    hoods.push_back({"learned", options.learned, {"learned", 0, 0, 0, options.initialDifficulty}});

  LnsResult result;
  result.schedule = start;
  result.makespan = result.startMakespan = makespan(start);
  double total = totalFinish(start);
  Rng rng(options.seed);
  const int minFreed = std::clamp(options.minFreed, 1, T);
  const int maxFreed = std::clamp(options.maxFreed, minFreed, T);
  result.stopReason = StopReason::TimeLimit;
  long long stall = 0;
  // How many tasks a neighbourhood frees now: its difficulty's share of [minFreed, maxFreed].
  const auto sizeOf = [&](const Neighbourhood& h) {
    return minFreed + static_cast<int>(std::lround(h.stats.difficulty * (maxFreed - minFreed)));
  };
  const int insertions = options.insertionsPerMilp >= 0 ? options.insertionsPerMilp
                         : T > 40                       ? 50
                                                        : 0;
  // Takes a candidate that is feasible (the validator has the last word) and no worse in
  // makespan, then in total finish time; true when the search must stop (the callback).
  const auto offer = [&](const Schedule& candidate, NeighbourhoodStats& stats) {
    if (!validateSchedule(inst, candidate).feasible) return false;
    const double ms = makespan(candidate), tf = totalFinish(candidate);
    const bool better = ms < result.makespan - 1e-9;
    if (!better && !(ms <= result.makespan + 1e-9 && tf < total - 1e-9)) return false;
    result.schedule = candidate;
    total = tf;
    if (!better) return false;
    stall = 0;
    result.makespan = ms;
    ++result.improvements;
    ++stats.improvements;
    result.trajectory.push_back({since(t0), ms, -kInf});
    if (options.onIncumbent && !options.onIncumbent(since(t0), ms)) {
      result.stopReason = StopReason::Callback;
      return true;
    }
    return false;
  };
  double lastProgress = since(t0);
  while (true) {
    if (options.onProgress && since(t0) - lastProgress >= options.progressSeconds) {
      lastProgress = since(t0);
      options.onProgress(lastProgress, result.iterations, result.makespan);
    }
    if (result.makespan <= options.targetMakespan) {
      result.stopReason = StopReason::Target;
      break;
    }
    if (options.maxStall > 0 && stall >= options.maxStall) {
      result.stopReason = StopReason::Stall;
      break;
    }
    if (interruptRequested()) {
      result.stopReason = StopReason::Interrupted;
      break;
    }
    if (options.maxIterations > 0 && result.iterations >= options.maxIterations) {
      result.stopReason = StopReason::Iterations;
      break;
    }
    const double left = options.timeLimitSeconds - since(t0);
    if (left <= 0) break;
    ++result.iterations;
    ++stall;
    Neighbourhood& h = hoods[rng.below(hoods.size())];
    ++h.stats.tries;
    const int count = sizeOf(h);
    std::vector<char> freed(T, 0);
    for (int k : h.choose(inst, result.schedule, count, rng))
      if (k >= 0 && k < T) freed[k] = 1;
    SearchState state(inst, result.schedule);
    std::vector<int> preferred(T, -1);
    for (int k = 0; k < T; ++k) {
      preferred[k] = result.schedule.tasks[k].agent;
      if (freed[k]) state.remove(k);
    }
    SubproblemOptions sub = options.sub;
    sub.timeLimitSeconds = std::min(sub.timeLimitSeconds, std::max(0.01, left));
    sub.seed = static_cast<int>(rng.below(1u << 30)) + 1;
    const SubproblemResult r =
        solveSubproblem(inst, state.sequences(), freed, sub, &result.schedule, preferred);
    const bool solved = r.status == SolveStatus::Optimal;
    spdlog::debug(
        "lns {} {}: {} freed, {} columns ({} integer), {} after {:.3f} s, {} nodes, "
        "makespan {:.3f}",
        result.iterations, h.name, count, r.numColumns, r.numIntegers, toString(r.status),
        r.seconds, r.nodes, r.schedule ? makespan(*r.schedule) : kInf);
    if (solved) {
      ++h.stats.solvedOptimal;
      h.stats.difficulty =
          std::min(1.0, h.stats.difficulty + 0.1 * (1.0 - h.stats.difficulty) + 0.01);
    } else {
      h.stats.difficulty = std::max(0.0, 0.8 * h.stats.difficulty);
    }
    if (r.schedule && offer(*r.schedule, h.stats)) break;
    // Cheap steps between two sub-MILPs: the same neighbourhoods, re-inserted by insertion.
    bool stop = false;
    for (int n = 0; n < insertions && !stop; ++n) {
      if (interruptRequested() || since(t0) >= options.timeLimitSeconds) break;
      Neighbourhood& g = hoods[rng.below(hoods.size())];
      std::vector<int> out = g.choose(inst, result.schedule, sizeOf(g), rng);
      SearchState trial(inst, result.schedule);
      std::vector<std::pair<double, int>> order;
      for (int k : out)
        if (k >= 0 && k < T && trial.agentOf(k) >= 0) {
          trial.remove(k);
          const Task& t = inst.task(k);
          order.push_back(
              {t.deadlineSeconds + rng.uniform(0.0, 0.5) * (t.deadlineSeconds - t.releaseSeconds),
               k});
        }
      std::sort(order.begin(), order.end());
      ++result.insertionSteps;
      bool placed = true;
      for (const auto& [key, k] : order)
        if (!insertCheapest(trial, k, 0.0, rng)) {
          placed = false;
          break;
        }
      if (!placed) continue;
      const TimingResult timed = trial.timed();
      if (!timed.complete) continue;
      if (insertionCost(inst, timed.schedule).late > 1e-9) continue;
      stop = offer(timed.schedule, g.stats);
    }
    if (stop) break;
  }
  for (const auto& h : hoods) result.neighbourhoods.push_back(h.stats);
  result.seconds = since(t0);
  return result;
}

}  // namespace headstart
