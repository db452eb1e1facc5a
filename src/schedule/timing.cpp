#include "headstart/schedule/timing.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

#include "headstart/world/instance.hpp"

namespace headstart {

TimingEngine::TimingEngine(const Instance& instance, OrderHandling order)
    : instance_(instance),
      order_(order),
      freeAt_(instance.numAgents(), 0.0),
      last_(instance.numAgents(), -1) {
  assert(instance.hasTravel());
  schedule_.tasks.assign(instance.numTasks(), ScheduledTask{});
}

bool TimingEngine::canAppend(int agent, int task) const {
  if (agent < 0 || agent >= instance_.numAgents() || task < 0 || task >= instance_.numTasks())
    return false;
  if (scheduled(task) || !instance_.canDo(agent, task)) return false;
  const int prev = last_[agent];
  const double travel = prev < 0 ? instance_.travelFromStart(agent, task)
                                 : instance_.travelBetween(agent, prev, task);
  return std::isfinite(travel);
}

bool TimingEngine::ready(int task) const {
  if (order_ == OrderHandling::Ignore) return true;
  for (int c : instance_.incomingOrder(task))
    if (!scheduled(instance_.order()[c].before)) return false;
  return true;
}

double TimingEngine::earliestStart(int agent, int task) const {
  assert(canAppend(agent, task) && ready(task) && !scheduled(task));
  const int prev = last_[agent];
  const double arrival = prev < 0 ? instance_.travelFromStart(agent, task)
                                  : freeAt_[agent] + instance_.travelBetween(agent, prev, task);
  double start = std::max(arrival, instance_.task(task).releaseSeconds);
  if (order_ == OrderHandling::Respect)
    for (int c : instance_.incomingOrder(task)) {
      const OrderConstraint& oc = instance_.order()[c];
      start = std::max(start, schedule_.tasks[oc.before].finish + oc.waitSeconds);
    }
  return start;
}

double TimingEngine::earliestFinish(int agent, int task) const {
  return earliestStart(agent, task) + instance_.duration(agent, task);
}

double TimingEngine::append(int agent, int task) {
  // Checked in every build: a caller that appends an impossible pair would otherwise write
  // out of bounds or time a task at infinity.
  if (!canAppend(agent, task) || !ready(task))
    throw std::invalid_argument(fmt::format(
        "timing engine: cannot append task {} to agent {} (unable, unreachable from its last "
        "stop, already scheduled, or waiting for a predecessor)",
        task, agent));
  const double start = earliestStart(agent, task);
  const double finish = start + instance_.duration(agent, task);
  schedule_.tasks[task] = {agent, start, finish};
  freeAt_[agent] = finish;
  last_[agent] = task;
  ++numScheduled_;
  return finish;
}

TimingResult timeSequences(const Instance& instance, const std::vector<std::vector<int>>& sequences,
                           OrderHandling order) {
  TimingResult result;
  const int A = instance.numAgents(), T = instance.numTasks();
  if (static_cast<int>(sequences.size()) != A) {
    result.problem = fmt::format("{} sequences for {} agents", sequences.size(), A);
    return result;
  }
  std::vector<int> count(T, 0);
  for (int i = 0; i < A; ++i)
    for (int k : sequences[i]) {
      if (k < 0 || k >= T) {
        result.problem = fmt::format("task index {} does not exist", k);
        return result;
      }
      if (!instance.canDo(i, k)) {
        result.problem = fmt::format("agent \"{}\" cannot do task \"{}\"", instance.agent(i).id,
                                     instance.task(k).id);
        return result;
      }
      ++count[k];
    }
  for (int k = 0; k < T; ++k)
    if (count[k] != 1) {
      result.problem =
          fmt::format("task \"{}\" is assigned {} times", instance.task(k).id, count[k]);
      return result;
    }
  TimingEngine engine(instance, order);
  std::vector<std::size_t> next(A, 0);
  bool progress = true;
  while (progress) {
    progress = false;
    for (int i = 0; i < A; ++i)
      while (next[i] < sequences[i].size() && engine.ready(sequences[i][next[i]])) {
        if (!engine.canAppend(i, sequences[i][next[i]])) {
          const int k = sequences[i][next[i]];
          const int prev = engine.lastTask(i);
          result.schedule = engine.schedule();
          result.problem = fmt::format(
              "agent \"{}\" has no path to task \"{}\" from {}", instance.agent(i).id,
              instance.task(k).id,
              prev < 0 ? std::string("its start") : "\"" + instance.task(prev).id + "\"");
          return result;
        }
        engine.append(i, sequences[i][next[i]++]);
        progress = true;
      }
  }
  result.schedule = engine.schedule();
  if (engine.numScheduled() != T) {
    std::string blocked;
    for (int i = 0; i < A; ++i)
      if (next[i] < sequences[i].size())
        blocked += fmt::format(" \"{}\" waits at \"{}\";", instance.agent(i).id,
                               instance.task(sequences[i][next[i]]).id);
    result.problem = "the agents' orders contradict the order constraints (deadlock):" + blocked;
    return result;
  }
  result.complete = true;
  return result;
}

}  // namespace headstart
