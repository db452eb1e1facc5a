// The one timing engine: earliest start times for a given assignment and per-agent order.
// Every method (heuristics, MILP read-back, learned policies, the generator's witness) builds
// its schedules through it.
#pragma once

#include <string>
#include <vector>

#include "headstart/world/schedule.hpp"

namespace headstart {

class Instance;

/// Whether starts wait for order constraints. The paper's EDF ignores them (and the
/// validator then finds the violations); everything else respects them.
enum class OrderHandling { Respect, Ignore };

/// A partial schedule grown by appending tasks to the end of agents' sequences; each task
/// starts as early as travel, its release and (when respected) its predecessors allow.
class TimingEngine {
 public:
  TimingEngine(const Instance& instance, OrderHandling order);

  /// The task is unscheduled, the agent has the skill, and a finite path leads to the task
  /// from the agent's last stop (or its start).
  bool canAppend(int agent, int task) const;
  /// All of the task's predecessors are scheduled (always true when order is ignored).
  bool ready(int task) const;
  bool scheduled(int task) const { return schedule_.tasks[task].agent >= 0; }
  /// Earliest start of `task` appended to `agent` now (requires canAppend and ready).
  double earliestStart(int agent, int task) const;
  double earliestFinish(int agent, int task) const;
  /// Appends at the earliest start; returns the finish time. Throws std::invalid_argument
  /// (in every build) unless canAppend(agent, task) and ready(task).
  double append(int agent, int task);

  int numScheduled() const { return numScheduled_; }
  /// The schedule so far; unscheduled tasks have agent -1.
  const Schedule& schedule() const { return schedule_; }
  double agentFreeAt(int agent) const { return freeAt_[agent]; }
  int lastTask(int agent) const { return last_[agent]; }

 private:
  const Instance& instance_;
  OrderHandling order_;
  Schedule schedule_;
  std::vector<double> freeAt_;
  std::vector<int> last_;
  int numScheduled_ = 0;
};

struct TimingResult {
  Schedule schedule;
  bool complete = false;  ///< false when the sequences cannot be timed (see problem)
  std::string problem;    ///< why: an incapable agent, a missing task, a deadlock
};

/// Times complete per-agent sequences. Fails (complete = false) when a task is missing or
/// repeated, an agent cannot do a task it is given, or the agents' orders and the order
/// constraints wait on each other in a cycle.
TimingResult timeSequences(const Instance& instance, const std::vector<std::vector<int>>& sequences,
                           OrderHandling order);

}  // namespace headstart
