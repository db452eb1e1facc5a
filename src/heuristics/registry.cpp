// The built-in heuristics, one line each: a new one is its Policy (its own file) and a line
// here (docs/architecture.md, "Add a heuristic").
#include "headstart/heuristics/policy.hpp"

namespace headstart {

std::unique_ptr<Policy> makeLeastSlackPolicy();  // least_slack.cpp

const std::vector<HeuristicInfo>& heuristicRegistry() {
  static const std::vector<HeuristicInfo> registry = {
      {"edf",
       "earliest deadline first, to the agent that finishes first (ignores order constraints)",
       [] { return std::make_unique<EdfPolicy>(); }},
      {"cedf", "constraint-aware EDF: only tasks whose predecessors are scheduled are eligible",
       [] { return std::make_unique<ConstraintAwareEdfPolicy>(); }},
      {"lst",
       "least slack first: the ready task with the least slack (deadline minus its earliest "
       "finish now), to that agent (weaker than cedf: docs/benchmarks.md)",
       makeLeastSlackPolicy},
  };
  return registry;
}

std::unique_ptr<Policy> makeHeuristicPolicy(const std::string& name) {
  for (const HeuristicInfo& h : heuristicRegistry())
    if (h.name == name) return h.make();
  return nullptr;
}

std::vector<std::string> heuristicPolicyNames() {
  std::vector<std::string> names;
  for (const HeuristicInfo& h : heuristicRegistry()) names.push_back(h.name);
  return names;
}

}  // namespace headstart
