// Small hand-made instances shared by the tests.
#pragma once

#include <stdlib.h>

#include <optional>
#include <string>

#include "headstart/gen/generator.hpp"
#include "headstart/milp/scheduling_solver.hpp"
#include "headstart/motion/planner.hpp"
#include "headstart/world/instance.hpp"

namespace headstart::test {

#ifdef HEADSTART_TEST_UNDER_SANITIZER
inline constexpr bool kUnderSanitizer = true;
#else
inline constexpr bool kUnderSanitizer = false;
#endif

/// Sets an environment variable for one scope, and puts back what was there.
struct ScopedEnv {
  std::string name;
  std::optional<std::string> old;
  ScopedEnv(const std::string& n, const std::string& value) : name(n) {
    if (const char* v = std::getenv(n.c_str())) old = v;
    ::setenv(n.c_str(), value.c_str(), 1);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;
  ~ScopedEnv() {
    if (old)
      ::setenv(name.c_str(), old->c_str(), 1);
    else
      ::unsetenv(name.c_str());
  }
};

/// The full MILP with `solver` on formulation `f`, within `limit` seconds.
inline MilpSolveOptions milpOptions(const std::string& solver, Formulation f, double limit = 60) {
  MilpSolveOptions o;
  o.solver = solver;
  o.formulation = f;
  o.solverOptions.timeLimitSeconds = limit;
  return o;
}

/// How many seeds a numerical property test runs: `full` in the Release suite, `sanitized`
/// under AddressSanitizer (which checks memory, not more numerics, and is ~5x slower).
constexpr int seeds(int full, int sanitized) {
  return kUnderSanitizer ? sanitized : full;
}

/// A 20 x 20 site with one square obstacle in the middle, 2 agents and 3 tasks; no order
/// constraints, wide windows. Callers adjust the data, then build the Instance.
inline InstanceData smallSite() {
  InstanceData d;
  d.name = "small";
  d.siteWidthMeters = 20;
  d.siteHeightMeters = 20;
  d.obstacles.push_back({"B0", ObstacleKind::Building, {{8, 8}, {12, 8}, {12, 12}, {8, 12}}});
  d.agents.push_back({"a0", {2, 2}, 1.0, 0.5});
  d.agents.push_back({"a1", {18, 2}, 2.0, 1.0});
  d.tasks.push_back({"t0", {2, 18}, 0, 100, {5, 6}});
  d.tasks.push_back({"t1", {18, 18}, 0, 100, {4, kCannotDo}});
  d.tasks.push_back({"t2", {10, 4}, 0, 100, {3, 3}});
  return d;
}

inline Instance plannedSmall(InstanceData d = smallSite()) {
  return planInstance(Instance(std::move(d)), PlannerOptions{});
}

inline GeneratorParams paramsOfSize(int agents, int tasks) {
  GeneratorParams p;
  p.numAgents = agents;
  p.numTasks = tasks;
  return p;
}

}  // namespace headstart::test
