#include <algorithm>
#include <numeric>

#include "headstart/heuristics/policy.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

namespace {

// The able agent that would finish `task` first if it were appended now (ties: lower index);
// -1 when no able agent can reach it from where it stands.
int fastestFinisher(const TimingEngine& engine, const Instance& instance, int task) {
  int best = -1;
  double bestFinish = kUnreachable;
  for (int i = 0; i < instance.numAgents(); ++i)
    if (engine.canAppend(i, task)) {
      const double f = engine.earliestFinish(i, task);
      if (f < bestFinish) bestFinish = f, best = i;
    }
  return best;
}

bool earlierDeadline(const Instance& inst, int a, int b) {
  const double da = inst.task(a).deadlineSeconds, db = inst.task(b).deadlineSeconds;
  return da != db ? da < db : a < b;
}

}  // namespace

Schedule EdfPolicy::schedule(const Instance& instance) const {
  std::vector<int> order(instance.numTasks());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return earlierDeadline(instance, a, b); });
  TimingEngine engine(instance, OrderHandling::Ignore);
  for (int k : order)
    if (const int agent = fastestFinisher(engine, instance, k); agent >= 0) engine.append(agent, k);
  return engine.schedule();
}

Schedule ConstraintAwareEdfPolicy::schedule(const Instance& instance) const {
  TimingEngine engine(instance, OrderHandling::Respect);
  const int T = instance.numTasks();
  // Tasks no agent can reach from where it stands are skipped (left unscheduled, as are
  // their successors); the validator names them.
  std::vector<char> stuck(T, 0);
  while (true) {
    int next = -1, agent = -1;
    for (int k = 0; k < T; ++k)
      if (!engine.scheduled(k) && !stuck[k] && engine.ready(k) &&
          (next < 0 || earlierDeadline(instance, k, next)))
        next = k;
    if (next < 0) break;
    agent = fastestFinisher(engine, instance, next);
    if (agent < 0) {
      stuck[next] = 1;
      continue;
    }
    engine.append(agent, next);
  }
  return engine.schedule();
}

std::unique_ptr<Policy> makeHeuristicPolicy(const std::string& name) {
  if (name == "edf") return std::make_unique<EdfPolicy>();
  if (name == "cedf") return std::make_unique<ConstraintAwareEdfPolicy>();
  return nullptr;
}

std::vector<std::string> heuristicPolicyNames() {
  return {"edf", "cedf"};
}

}  // namespace headstart
