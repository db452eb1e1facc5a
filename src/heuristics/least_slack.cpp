// Least slack first: a constraint-aware dispatch rule beside cEDF. Among the tasks whose
// predecessors are scheduled, the one with the least slack goes next (its deadline minus the
// earliest finish any able agent could give it now), to that agent. Where cEDF looks at
// deadlines alone, this one also sees how far the task is and how long it takes: a task due
// later but far away, or long, can go first.
#include <memory>
#include <vector>

#include "headstart/heuristics/policy.hpp"
#include "headstart/schedule/timing.hpp"
#include "headstart/world/instance.hpp"

namespace headstart {

namespace {

class LeastSlackPolicy : public Policy {
 public:
  std::string name() const override { return "lst"; }
  Schedule schedule(const Instance& instance) const override {
    TimingEngine engine(instance, OrderHandling::Respect);
    const int T = instance.numTasks();
    // Tasks no able agent can reach are left unscheduled (the validator names them).
    std::vector<char> stuck(T, 0);
    while (true) {
      int next = -1, nextAgent = -1;
      double least = kUnreachable;
      for (int k = 0; k < T; ++k) {
        if (engine.scheduled(k) || stuck[k] || !engine.ready(k)) continue;
        const int agent = fastestFinisher(engine, instance, k);
        if (agent < 0) {
          stuck[k] = 1;
          continue;
        }
        // A task that can no longer be on time waits for the others (least slack first would
        // put the doomed ones first and make more of them late): its key is its deadline
        // after every task still meetable.
        const double deadline = instance.task(k).deadlineSeconds;
        const double slack = deadline - engine.earliestFinish(agent, k);
        const double key = slack >= 0 ? slack : kMaxTimeSeconds * 4 + deadline;
        if (next < 0 || key < least) least = key, next = k, nextAgent = agent;
      }
      if (next < 0) break;
      engine.append(nextAgent, next);
    }
    return engine.schedule();
  }
};

}  // namespace

std::unique_ptr<Policy> makeLeastSlackPolicy() {
  return std::make_unique<LeastSlackPolicy>();
}

}  // namespace headstart
