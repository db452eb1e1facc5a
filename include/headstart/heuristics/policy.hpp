// One interface for every constructive way of producing a schedule: the heuristics here and
// the learned policies. Each builds its schedule through the timing engine.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "headstart/schedule/schedule.hpp"

namespace headstart {

class Instance;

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
};

/// The built-in policy of that name ("edf", "cedf"), or nullptr.
std::unique_ptr<Policy> makeHeuristicPolicy(const std::string& name);
std::vector<std::string> heuristicPolicyNames();

}  // namespace headstart
