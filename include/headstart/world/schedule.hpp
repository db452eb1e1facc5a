// A schedule: for each task, the agent that does it, its start and its finish.
#pragma once

#include <string>
#include <vector>

namespace headstart {

/// One task's place in a schedule. Times in seconds from the start of the plan.
struct ScheduledTask {
  int agent = -1;
  double start = 0.0;
  double finish = 0.0;
  friend bool operator==(const ScheduledTask&, const ScheduledTask&) = default;
};

/// A complete schedule, indexed by task. Each agent's order follows from the start times.
struct Schedule {
  std::vector<ScheduledTask> tasks;
  friend bool operator==(const Schedule&, const Schedule&) = default;
};

/// Each agent's tasks in order of start time (ties broken by task index).
std::vector<std::vector<int>> agentSequences(const Schedule& schedule, int numAgents);

/// The latest finish time (0 for an empty schedule).
double makespan(const Schedule& schedule);

/// The sum of the tasks' finish times (the LNS's tie-break after the makespan).
double totalFinish(const Schedule& schedule);

}  // namespace headstart
