// One interface for every constructive way of producing a schedule: the heuristics here and
// the learned policies. Each builds its schedule through the timing engine.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "headstart/world/schedule.hpp"

namespace headstart {

class Instance;
class TimingEngine;

/// The able agent that would finish `task` first if it were appended to the engine's schedule
/// now (ties: the lower index); -1 when no able agent can reach it from where it stands. The
/// dispatch step the heuristics share.
int fastestFinisher(const TimingEngine& engine, const Instance& instance, int task);

class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string name() const = 0;
  /// A structurally valid schedule: each task at most once, by an agent able to do it and
  /// reach it. It may break windows or order constraints; the validator says which. A task
  /// is left unscheduled (agent -1) only when no able agent can reach it from where it
  /// stands (an unreachable pair in the travel data).
  virtual Schedule schedule(const Instance& instance) const = 0;
};

/// Earliest deadline first, as the paper describes: tasks in deadline order, each to the
/// agent that finishes it first, ignoring order constraints.
class EdfPolicy : public Policy {
 public:
  std::string name() const override { return "edf"; }
  Schedule schedule(const Instance& instance) const override;
};

/// Constraint-aware EDF: only tasks whose predecessors are scheduled are eligible; among them
/// the earliest deadline goes first, to the agent that finishes it first; starts wait for
/// predecessors plus their waits.
class ConstraintAwareEdfPolicy : public Policy {
 public:
  std::string name() const override { return "cedf"; }
  Schedule schedule(const Instance& instance) const override;
  /// Randomised (the non-learned counterpart of a learned policy's sampled rollouts): at each
  /// step the ready task is drawn with weight exp(-(deadline - earliest ready deadline) /
  /// (temperature x mean fastest duration)) and its agent with weight exp(-(finish - earliest
  /// finish) / (temperature x mean fastest duration)); as the temperature goes to 0 this is
  /// schedule(). Seeded: the same seed gives the same schedule.
  Schedule sample(const Instance& instance, std::uint64_t seed, double temperature) const;
};

/// The best of several schedules of one instance and how it was chosen.
struct BestRollout {
  Schedule schedule;
  int rollouts = 0;        ///< how many were compared
  int chosen = 0;          ///< which (0: the first, the greedy one where rollouts are made)
  int feasible = 0;        ///< how many were feasible as they stood
  double violation = 0.0;  ///< the chosen one's violationShare (0: feasible)
};
/// The best by the validator: a feasible schedule with the smallest makespan, else the one of
/// least violationShare (then makespan); ties go to the earlier. Throws std::invalid_argument
/// for no schedules.
BestRollout bestOf(const Instance& instance, std::vector<Schedule> schedules);

/// A built-in heuristic: its name (the method's), a line for help texts, and its maker. The
/// registry (src/heuristics/registry.cpp, one line each) is where a new heuristic is added:
/// from there it is a constructive method everywhere (solve, a start, bench, evaluate).
struct HeuristicInfo {
  std::string name;
  std::string description;
  std::function<std::unique_ptr<Policy>()> make;
};
const std::vector<HeuristicInfo>& heuristicRegistry();

/// The built-in policy of that name ("edf", "cedf"), or nullptr.
std::unique_ptr<Policy> makeHeuristicPolicy(const std::string& name);
std::vector<std::string> heuristicPolicyNames();

}  // namespace headstart
